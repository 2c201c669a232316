<!--
  rlpipe's lunar lander: Gymnasium's LunarLander-v3 (Box2D) rebuilt in MuJoCo.

  Units are Box2D's world units: 1 unit = 30 px of Gymnasium's viewport (SCALE = 30), so the scene
  is 600/30 = 20 units wide and 400/30 = 13.33 units tall, and every length below is a Box2D length
  in px divided by 30. Masses and forces are Box2D's too, so gravity -10 and the engine forces give
  Gymnasium's accelerations.

  The world is planar in the x-z plane (the cameras look along +y): x to the right, z up. The pad
  top is z = 0, between two flags at x = -2 and x = +2 (Box2D's helipad_x1/x2: two chunks of
  2 units either side of the centre); the floor is Box2D's y = 0, H/4 = 3.33 units below the pad.

  Lean by design (speed is a requirement): the lander collides through 3 geoms (hull box, two leg
  boxes) and the ground through 10 (floor plane, pad box, 8 terrain boxes, see terrain.py); all
  other geoms are visual (contype = conaffinity = 0, mass 0) and physics.py compiles the stepping
  models with discardvisual, so they cost nothing per step (-20 % per physics step, measured);
  only the renderer keeps them. Lander geoms have contype 1 / conaffinity 0, ground geoms
  contype 0 / conaffinity 1: only lander-ground pairs are ever tested.

  Box2D's skin: Box2D keeps polygons apart by their radius (b2_polygonRadius = 0.01 on each shape,
  0.02 for a pair, less its linear slop when resting), so its shapes collide as if 0.015 to 0.02
  units larger than drawn: a Box2D lander rests with its feet 0.015 above the ground and
  "crashes" when its hull comes within 0.02 of it. The lander's collision boxes carry that skin
  (legs + 0.015, hull + 0.02): rest height and hull clearance are Box2D's.
-->
<mujoco model="rlpipe_lander">
  <compiler angle="radian" autolimits="true"/>

  <!-- timestep 0.01 s: 2 physics steps per 50 Hz control step (Gymnasium's FPS) and 5 per 20 Hz
       step (the paper's tasks). bench/bench_lander_env.py measures it against 0.005 and 0.0025 s.
       implicitfast integrates the leg dampers and the attitude servo implicitly. Gravity is set
       per task from Python (land: -10, Gymnasium's default). Midphase is off because terrain
       geoms move per lander after compilation (and it is faster here without it). -->
  <option timestep="0.01" integrator="implicitfast" cone="elliptic" impratio="10" gravity="0 0 -10">
    <flag midphase="disable"/>
  </option>

  <visual>
    <!-- off-screen frames up to 600 x 500: Gymnasium's 600 x 400 viewport, the paper's square scene -->
    <global offwidth="600" offheight="500"/>
    <quality shadowsize="0"/>
    <headlight ambient="0.6 0.6 0.6" diffuse="0.4 0.4 0.4" specular="0 0 0"/>
  </visual>

  <default>
    <default class="ground">
      <!-- Box2D: ground friction 0.1 and leg friction 0.2, mixed as sqrt(0.1 * 0.2) = 0.14;
           MuJoCo mixes by max, so both sides carry the mixed value. -->
      <geom contype="0" conaffinity="1" friction="0.14 0.005 0.0001" rgba="0.82 0.82 0.85 1"/>
    </default>
    <default class="lander">
      <geom contype="1" conaffinity="0" friction="0.14 0.005 0.0001" rgba="0.5 0.4 0.9 1"/>
    </default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="1" mass="0"/>
    </default>
    <default class="touch">
      <site type="box" group="4" rgba="1 0 0 0.2"/>
    </default>
    <default class="thruster">
      <site type="sphere" size="0.04" group="3" rgba="1 0.6 0 1"/>
    </default>
    <default class="flame">
      <!-- alpha 0 hides a flame; the renderer lights the flames of the engines that fired -->
      <geom type="capsule" contype="0" conaffinity="0" group="1" mass="0" rgba="1 0.55 0.1 0"/>
    </default>
  </default>

  <worldbody>
    <!-- Side views. Orthographic cameras: fovy is the visible height in units. "scene" frames
         Gymnasium's viewport (20 x 13.33, floor to 10 above the pad); "paper_scene" frames the
         paper's 500 x 500 px scene, 20 x 20 units above the ground, with a small margin. -->
    <camera name="scene" mode="fixed" projection="orthographic" fovy="13.3333"
            pos="0 -30 3.3333" xyaxes="1 0 0 0 0 1"/>
    <camera name="paper_scene" mode="fixed" projection="orthographic" fovy="20.5"
            pos="0 -30 10" xyaxes="1 0 0 0 0 1"/>

    <geom name="sky" class="visual" type="box" pos="0 5 8" size="20 0.01 20" rgba="0 0 0.04 1"/>

    <!-- Floor: Box2D's y = 0 edge. A plane is the cheapest collider. -->
    <geom name="floor" class="ground" type="plane" pos="0 0 -3.3333" size="0 0 1"/>
    <!-- Landing pad, x in [-2, 2], top at z = 0, down to the floor; a little deeper (y) than the
         terrain boxes so that it is drawn in front of their buried corners. -->
    <geom name="pad" class="ground" type="box" pos="0 0 -1.6667" size="2 0.42 1.6667"
          rgba="0.6 0.6 0.66 1"/>

    <!-- Flags at the pad's ends: poles 50 px high, pennants 25 x 10 px (Gymnasium's drawing). -->
    <geom name="pole_left" class="visual" type="box" pos="-2 -0.45 0.8333" size="0.02 0.02 0.8333"
          rgba="1 1 1 1"/>
    <geom name="flag_left" class="visual" type="box" pos="-1.5833 -0.45 1.5" size="0.4167 0.02 0.1667"
          rgba="0.8 0.8 0 1"/>
    <geom name="pole_right" class="visual" type="box" pos="2 -0.45 0.8333" size="0.02 0.02 0.8333"
          rgba="1 1 1 1"/>
    <geom name="flag_right" class="visual" type="box" pos="2.4167 -0.45 1.5"
          size="0.4167 0.02 0.1667" rgba="0.8 0.8 0 1"/>

    <!-- Uneven terrain: Box2D's 10 chunks of 2 units minus the 2 pad chunks. terrain_<k> is a box
         whose top face is one segment of the polyline; terrain_fill_<k> (visual) fills the ground
         below it. Shown flat at the pad's height here: terrain.py computes, and physics.py writes,
         the position, orientation and size of these geoms in each lander's own MjModel at every
         reset. -->
    <geom name="terrain_0" class="ground" type="box" pos="-9 0 -1" size="1 0.4 1"/>
    <geom name="terrain_1" class="ground" type="box" pos="-7 0 -1" size="1 0.4 1"/>
    <geom name="terrain_2" class="ground" type="box" pos="-5 0 -1" size="1 0.4 1"/>
    <geom name="terrain_3" class="ground" type="box" pos="-3 0 -1" size="1 0.4 1"/>
    <geom name="terrain_4" class="ground" type="box" pos="3 0 -1" size="1 0.4 1"/>
    <geom name="terrain_5" class="ground" type="box" pos="5 0 -1" size="1 0.4 1"/>
    <geom name="terrain_6" class="ground" type="box" pos="7 0 -1" size="1 0.4 1"/>
    <geom name="terrain_7" class="ground" type="box" pos="9 0 -1" size="1 0.4 1"/>
    <geom name="terrain_fill_0" class="visual" type="box" pos="-9 0 -1.6667" size="1 0.4 1.6667"
          rgba="0.82 0.82 0.85 1"/>
    <geom name="terrain_fill_1" class="visual" type="box" pos="-7 0 -1.6667" size="1 0.4 1.6667"
          rgba="0.82 0.82 0.85 1"/>
    <geom name="terrain_fill_2" class="visual" type="box" pos="-5 0 -1.6667" size="1 0.4 1.6667"
          rgba="0.82 0.82 0.85 1"/>
    <geom name="terrain_fill_3" class="visual" type="box" pos="-3 0 -1.6667" size="1 0.4 1.6667"
          rgba="0.82 0.82 0.85 1"/>
    <geom name="terrain_fill_4" class="visual" type="box" pos="3 0 -1.6667" size="1 0.4 1.6667"
          rgba="0.82 0.82 0.85 1"/>
    <geom name="terrain_fill_5" class="visual" type="box" pos="5 0 -1.6667" size="1 0.4 1.6667"
          rgba="0.82 0.82 0.85 1"/>
    <geom name="terrain_fill_6" class="visual" type="box" pos="7 0 -1.6667" size="1 0.4 1.6667"
          rgba="0.82 0.82 0.85 1"/>
    <geom name="terrain_fill_7" class="visual" type="box" pos="9 0 -1.6667" size="1 0.4 1.6667"
          rgba="0.82 0.82 0.85 1"/>

    <!-- The lander. Its frame origin is Box2D's body origin and its qpos is world x, z, angle. -->
    <body name="hull" childclass="lander">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="z" type="slide" axis="0 0 1"/>
      <!-- Axis -y: a positive angle is counter-clockwise as the cameras see it, as in Box2D. -->
      <joint name="angle" type="hinge" axis="0 -1 0"/>
      <!-- Box2D's hull polygon (-14,17) (-17,0) (-17,-10) (17,-10) (17,0) (14,17) px at density 5:
           mass 4.8167, centroid 3.04 px above the origin, rotational inertia 0.7839 about the
           centroid (Box2D reports 0.8333 about the origin). -->
      <inertial pos="0 0 0.1013" mass="4.8167" diaginertia="0.7839 0.7839 0.7839"/>
      <!-- Collision: the polygon's bounding box, 34 x 27 px (box-box and box-plane pairs are far
           cheaper than a convex mesh), plus Box2D's skin of 0.02 (see the top of this file). The
           touch site is a little larger so that it holds the contact points of the hull. -->
      <geom name="hull" type="box" pos="0 0 0.1167" size="0.5867 0.3 0.47"/>
      <site name="hull_touch" class="touch" pos="0 0 0.1167" size="0.62 0.33 0.5"/>
      <geom name="hull_window" class="visual" type="cylinder" pos="0 -0.31 0.25" size="0.15 0.005"
            zaxis="0 1 0" rgba="0.75 0.85 1 1"/>
      <geom name="left_strut" class="visual" type="capsule" fromto="-0.5 0 -0.2 -0.74 0 -0.085"
            size="0.03" rgba="0.4 0.4 0.6 1"/>
      <geom name="right_strut" class="visual" type="capsule" fromto="0.5 0 -0.2 0.74 0 -0.085"
            size="0.03" rgba="0.4 0.4 0.6 1"/>

      <!-- Thrusters, as MuJoCo actuators on sites: force along the site's z axis (gear 0 0 F).
           Main engine: 4 px below the origin (Box2D's MAIN_ENGINE_Y_LOCATION), pushing up.
           Side engines: 14 px up and 12 px out (SIDE_ENGINE_HEIGHT, SIDE_ENGINE_AWAY). The "left"
           engine (Gymnasium's action 1) sits on the right side and blows to the right: it pushes
           the lander to the left and turns it counter-clockwise; the "right" engine mirrors it. -->
      <site name="main_engine" class="thruster" pos="0 0 -0.1333" zaxis="0 0 1"/>
      <!-- Box2D applies the main impulse at the dispersed nozzle point, pointing at the hull's
           origin: its line of action always passes through the origin, so its lateral part
           turns the lander about the origin's lever (0.09 under the centre of mass), not the
           nozzle's (0.22). The lateral actuator acts here. -->
      <site name="main_engine_line" class="thruster" pos="0 0 0" size="0.01"/>
      <site name="left_engine" class="thruster" pos="0.4 0 0.4667" zaxis="-1 0 0"/>
      <site name="right_engine" class="thruster" pos="-0.4 0 0.4667" zaxis="1 0 0"/>
      <geom name="main_flame" class="flame" fromto="0 0 -0.4 0 0 -0.85" size="0.12"/>
      <geom name="left_flame" class="flame" fromto="0.62 0 0.4667 0.85 0 0.4667" size="0.06"/>
      <geom name="right_flame" class="flame" fromto="-0.62 0 0.4667 -0.85 0 0.4667" size="0.06"/>

      <!-- Legs: Box2D's, as Gymnasium builds them. Each is a 4 x 16 px box (density 1: mass
           0.0711; here with Box2D's skin of 0.015) on a revolute joint at the hull's origin. The
           joint's limit is the extended pose (Box2D's lower limit, 0.4 rad from a reference of
           0.05: the leg's long axis 0.35 rad from vertical, its centre 0.832 out and 0.335
           down) and the leg can swing 0.5 rad from it (the foot up and out) to a second stop.
           Box2D presses each leg onto the first stop with a motor: extension at 0.3 rad/s with
           at most 40 N m (LEG_SPRING_TORQUE), the leg_motor actuators below. Standing takes
           about 23 N m per leg, so a lander at rest stands on rigid legs, its hull 0.27 above
           the ground; a touchdown that needs more than 40 N m swings them in, and 2 units/s
           straight down reaches the second stop and the hull (as in Box2D; tested). The limit's
           solimp makes it stiff under the motor's 40 N m (0.001 rad of give at rest). -->
      <body name="left_leg">
        <joint name="left_leg" type="hinge" axis="0 1 0" range="0 0.5" armature="0.01"
               solimplimit="0.99 0.999 0.001"/>
        <geom name="left_leg" type="box" pos="-0.832 0 -0.335" axisangle="0 1 0 0.35"
              size="0.0817 0.3 0.2817" mass="0.0711"/>
        <site name="left_leg_touch" class="touch" pos="-0.832 0 -0.335" axisangle="0 1 0 0.35"
              size="0.11 0.33 0.31"/>
      </body>
      <body name="right_leg">
        <joint name="right_leg" type="hinge" axis="0 -1 0" range="0 0.5" armature="0.01"
               solimplimit="0.99 0.999 0.001"/>
        <geom name="right_leg" type="box" pos="0.832 0 -0.335" axisangle="0 -1 0 0.35"
              size="0.0817 0.3 0.2817" mass="0.0711"/>
        <site name="right_leg_touch" class="touch" pos="0.832 0 -0.335" axisangle="0 -1 0 0.35"
              size="0.11 0.33 0.31"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- ctrl is the throttle in [0, 1] times the engine's random dispersion factor; gear is the
         nominal force. Box2D applies impulses of MAIN_ENGINE_POWER * 4/30 = 1.733 N s and
         SIDE_ENGINE_POWER * 12/30 = 0.24 N s per 1/50 s step: forces of 86.667 N and 12 N.
         Main-engine thrust-to-weight: 86.667 / (4.9589 * 10) = 1.75. The paper's tasks rescale
         the gears from Python. -->
    <general name="main_engine" site="main_engine" gear="0 0 86.667 0 0 0" ctrlrange="0 2"/>
    <!-- Lateral part of the main engine's dispersion (Box2D tilts the main impulse by up to
         atan(1/4) = 14 degrees): a force along the hull's x axis, at its origin (see the
         main_engine_line site). -->
    <general name="main_engine_lateral" site="main_engine_line" gear="86.667 0 0 0 0 0"
             ctrlrange="-1 1"/>
    <general name="left_engine" site="left_engine" gear="0 0 12 0 0 0" ctrlrange="0 2"/>
    <general name="right_engine" site="right_engine" gear="0 0 12 0 0 0" ctrlrange="0 2"/>
    <!-- Disturbances (Gymnasium's wind and turbulence): a force in N on the x slide and a torque
         in N m on the hinge; ctrl is the force itself. -->
    <general name="wind" joint="x" gear="1" ctrllimited="false"/>
    <general name="turbulence" joint="angle" gear="1" ctrllimited="false"/>
    <!-- Attitude rate servo of the paper's tasks ("rotation limited to 10 deg/s"): torque
         kv (ctrl - angular velocity), ctrl the commanded rate in rad/s, torque bounded so that
         contacts can still tip the lander. The land task switches it off (kv = 0). -->
    <velocity name="attitude" joint="angle" kv="20" forcerange="-8 8" ctrllimited="false"/>
    <!-- Box2D's leg motors: a velocity servo, torque kv (-0.3 - joint speed), towards extension
         (negative joint angles) only and at most 40 N m. gainprm 0: no control input, the set
         point -0.3 rad/s is in biasprm (-0.3 kv). kv = 400 saturates it at 40 N m for any
         compression, as Box2D's motor constraint does. One-sided, unlike Box2D's, which also
         brakes a leg that extends faster than 0.3 rad/s: MuJoCo's implicit integration leaves
         out the velocity derivative of a force-clamped actuator, so a light leg under a
         two-sided clamp flips between +40 and -40 N m every physics step (measured: the legs
         chattered and crept in). Without braking, a leg that a bounce unloads in flight
         snaps back to its stop within a few hundredths of a second instead of easing back. -->
    <general name="left_leg_motor" joint="left_leg" gainprm="0" biastype="affine"
             biasprm="-120 0 -400" forcerange="-40 0" ctrllimited="false"/>
    <general name="right_leg_motor" joint="right_leg" gainprm="0" biastype="affine"
             biasprm="-120 0 -400" forcerange="-40 0" ctrllimited="false"/>
  </actuator>

  <sensor>
    <touch name="hull_touch" site="hull_touch"/>
    <touch name="left_leg_touch" site="left_leg_touch"/>
    <touch name="right_leg_touch" site="right_leg_touch"/>
  </sensor>
</mujoco>
