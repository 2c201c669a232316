<!--
  rlpipe's walker: the lecture's two-legged Cartoon Walker (../shared/seeds/002_*.txt) as a planar
  MuJoCo robot. Units are metres, kilograms and seconds.

  The world is the x-z plane (cameras look along +y): x forward (to the right in the frames), z up.
  A torso slides in x and z and pitches (joint axes -y: a positive pitch lifts the nose). Each leg
  has three joints:
    hip    hinge (axis -y): positive swings the foot forward ("forward"), negative back ("back");
    lift   slide along the leg: 0 is the leg fully extended ("down", pressed on a stop), positive
           retracts the shin and lifts the foot ("up");
    ankle  hinge, not actuated: an equality constraint holds it at minus the hip angle, so the
           foot stays parallel to the torso, as if a parallelogram linkage ran down the leg.
  That coupling is what lets the walker stand on one flat foot: the torso is held level by the
  foot on the ground, and a hip that swings the standing leg back carries the torso forward
  instead of tipping it (a rigid flat foot would pitch the torso; a point foot could not balance).

  Lean by design (speed is a requirement): only the torso and the two feet collide, and only with
  the floor (walker geoms contype 1 / conaffinity 0, floor contype 0 / conaffinity 1); thighs and
  shins have mass but no contacts. Feet are capsules along x: two contact points each on a plane.
  Friction with the floor: MuJoCo mixes the two geoms' values by their maximum, so the feet carry
  a value below any floor's and the floor's own (set per walker from Python) is the one used.
-->
<mujoco model="rlpipe_walker">
  <compiler angle="radian" autolimits="true"/>

  <!-- timestep 10 ms: 50 physics steps per 0.5 s action. implicitfast integrates the position
       servos' damping implicitly, so the stiff lift servos stay stable at this step (a 5 ms step
       walks the lecture's gait alike, at twice the cost; a 20 ms step falls). -->
  <option timestep="0.01" integrator="implicitfast" cone="elliptic" gravity="0 0 -9.81"/>

  <visual>
    <global offwidth="640" offheight="480"/>
    <quality shadowsize="0"/>
    <headlight ambient="0.6 0.6 0.6" diffuse="0.4 0.4 0.4" specular="0 0 0"/>
  </visual>

  <asset>
    <!-- A pale sky behind the walker (the renderer's only asset; stepping never reads it). -->
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.7 0.9" rgb2="0.8 0.88 1"
             width="32" height="32"/>
  </asset>

  <default>
    <default class="walker">
      <geom contype="1" conaffinity="0" friction="0.1 0.005 0.0001" rgba="0.85 0.85 0.9 1"/>
      <joint armature="0.01" damping="0.5"/>
      <default class="limb">
        <geom type="capsule" contype="0" conaffinity="0"/>
      </default>
      <default class="left">
        <geom rgba="0.55 0.55 0.6 1"/>
      </default>
    </default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="1" mass="0"/>
    </default>
  </default>

  <worldbody>
    <light name="sun" pos="0 -2 4" dir="0 0.4 -1" directional="true"/>
    <!-- The floor: a plane collides everywhere; its size only bounds what is drawn. -->
    <geom name="floor" type="plane" size="60 2 0.1" contype="0" conaffinity="1"
          friction="0.9 0.005 0.0001" rgba="0.45 0.6 0.45 1"/>
    <!-- Metre marks on the floor, to see the walker move in the frames. -->
    <geom name="mark_0" class="visual" type="box" pos="0 0 0.001" size="0.015 0.3 0.001" rgba="1 1 1 1"/>
    <geom name="mark_1" class="visual" type="box" pos="1 0 0.001" size="0.015 0.3 0.001" rgba="1 1 1 1"/>
    <geom name="mark_2" class="visual" type="box" pos="2 0 0.001" size="0.015 0.3 0.001" rgba="1 1 1 1"/>
    <geom name="mark_3" class="visual" type="box" pos="3 0 0.001" size="0.015 0.3 0.001" rgba="1 1 1 1"/>
    <geom name="mark_4" class="visual" type="box" pos="4 0 0.001" size="0.015 0.3 0.001" rgba="1 1 1 1"/>
    <geom name="mark_5" class="visual" type="box" pos="5 0 0.001" size="0.015 0.3 0.001" rgba="1 1 1 1"/>

    <!-- The torso's frame origin is the hips' axis; qpos is world x, z, pitch (placed from
         Python: at qpos 0 the walker stands in the floor). -->
    <body name="torso" childclass="walker">
      <joint name="x" type="slide" axis="1 0 0" armature="0" damping="0"/>
      <joint name="z" type="slide" axis="0 0 1" armature="0" damping="0"/>
      <joint name="pitch" type="hinge" axis="0 -1 0" armature="0" damping="0"/>
      <!-- Side view that follows the walker's centre of mass, a little above it, looking
           slightly down (trackcom keeps the camera's orientation fixed). -->
      <camera name="side" mode="trackcom" pos="0 -1.7 0.15" xyaxes="1 0 0 0 0.15 1"/>
      <geom name="torso" type="box" pos="0 0 0.03" size="0.22 0.12 0.07" mass="6"/>
      <geom name="eye" class="visual" type="sphere" pos="0.17 -0.125 0.11" size="0.025"
            rgba="0.1 0.1 0.1 1"/>

      <!-- Right (white) leg, nearer the camera. Hip to ankle 0.36 m at full extension. -->
      <body name="right_thigh" pos="0 -0.08 0">
        <joint name="right_hip" type="hinge" axis="0 -1 0" range="-0.6 0.6"/>
        <geom name="right_thigh" class="limb" fromto="0 0 0 0 0 -0.2" size="0.035" mass="0.5"/>
        <body name="right_shin" pos="0 0 -0.36">
          <joint name="right_lift" type="slide" axis="0 0 1" range="0 0.15"/>
          <geom name="right_shin" class="limb" fromto="0 0 0 0 0 0.18" size="0.028" mass="0.3"/>
          <body name="right_foot">
            <joint name="right_ankle" type="hinge" axis="0 -1 0" range="-0.8 0.8"/>
            <geom name="right_foot" type="capsule" fromto="-0.2 0 0 0.2 0 0" size="0.03"
                  mass="0.2"/>
            <site name="right_foot" type="box" size="0.25 0.04 0.05" group="4"/>
          </body>
        </body>
      </body>

      <!-- Left (grey) leg, behind the torso as the camera sees it. -->
      <body name="left_thigh" pos="0 0.08 0" childclass="left">
        <joint name="left_hip" type="hinge" axis="0 -1 0" range="-0.6 0.6"/>
        <geom name="left_thigh" class="limb" fromto="0 0 0 0 0 -0.2" size="0.035" mass="0.5"/>
        <body name="left_shin" pos="0 0 -0.36">
          <joint name="left_lift" type="slide" axis="0 0 1" range="0 0.15"/>
          <geom name="left_shin" class="limb" fromto="0 0 0 0 0 0.18" size="0.028" mass="0.3"/>
          <body name="left_foot">
            <joint name="left_ankle" type="hinge" axis="0 -1 0" range="-0.8 0.8"/>
            <geom name="left_foot" type="capsule" fromto="-0.2 0 0 0.2 0 0" size="0.03"
                  mass="0.2"/>
            <site name="left_foot" type="box" size="0.25 0.04 0.05" group="4"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <equality>
    <!-- ankle = -hip: the foot stays parallel to the torso (the parallelogram linkage). -->
    <joint name="right_parallel" joint1="right_ankle" joint2="right_hip" polycoef="0 -1 0 0 0"
           solref="0.01 1"/>
    <joint name="left_parallel" joint1="left_ankle" joint2="left_hip" polycoef="0 -1 0 0 0"
           solref="0.01 1"/>
  </equality>

  <actuator>
    <!-- Position servos, in the order of the lecture's actions: 0 right up/down, 1 right
         back/forward, 2 left up/down, 3 left back/forward. ctrl is the joint target; the task
         sets it (discrete actions toggle it). A "down" target (-0.06 m) lies below the lift's
         stop, so the servo presses a standing leg onto the stop with 120 N, more than the
         walker's 78 N weight. The hips' torque bound, 15 N m, is what one flat foot can carry
         before it tips (weight x foot half length = 78 N x 0.2 m = 15.7 N m): a stiffer hip
         would pitch the walker over its toe or heel instead of carrying it forward. kp 150 N m
         per rad is several times the standing leg's gravity stiffness m g l = 28 N m/rad, so a
         leg holds its angle under the torso's weight. -->
    <position name="right_lift" joint="right_lift" kp="2000" kv="100" ctrlrange="-0.1 0.2"
              forcerange="-250 250"/>
    <position name="right_hip" joint="right_hip" kp="150" kv="18" ctrlrange="-0.6 0.6"
              forcerange="-15 15"/>
    <position name="left_lift" joint="left_lift" kp="2000" kv="100" ctrlrange="-0.1 0.2"
              forcerange="-250 250"/>
    <position name="left_hip" joint="left_hip" kp="150" kv="18" ctrlrange="-0.6 0.6"
              forcerange="-15 15"/>
  </actuator>

  <sensor>
    <touch name="right_foot" site="right_foot"/>
    <touch name="left_foot" site="left_foot"/>
  </sensor>

  <keyframe>
    <!-- Standing in the lecture's state 0: both legs back and down (hips at -0.25 rad), the
         feet on the floor: z = foot radius 0.03 + 0.36 cos 0.25. -->
    <key name="stand" qpos="0 0.3789 0  -0.25 0 0.25  -0.25 0 0.25"
         ctrl="-0.06 -0.25 -0.06 -0.25"/>
  </keyframe>
</mujoco>
