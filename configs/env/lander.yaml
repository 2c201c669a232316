# The MuJoCo lunar lander (rlpipe.envs.LanderEnv); task: land, direct_landing, stable_control.
defaults:
  - lander_schema
name: lander
task: land
num_envs: 16
