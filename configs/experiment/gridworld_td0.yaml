# @package _global_
# TD(0) prediction of the random policy's values on the 4x4 grid world.
defaults:
  - override /env: grid_world
  - override /algo: td0
env:
  num_envs: 8
algo:
  gamma: 1.0
  lr: 0.5
  lr_exponent: 0.6
  policy: random
collector:
  total_frames: 200000
logger:
  every_frames: 10000
checkpoint:
  every_frames: 100000
