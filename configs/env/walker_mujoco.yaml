# The MuJoCo walker (rlpipe.envs.WalkerEnv): the lecture's Cartoon Walker as physics.
# observation: joints (19 floats) or index (the 16-state index); continuous: the joint targets.
defaults:
  - walker_schema
name: walker
num_envs: 16
observation: joints
