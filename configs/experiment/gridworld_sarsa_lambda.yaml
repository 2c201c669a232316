# @package _global_
# Sarsa(lambda) with accumulating traces on the 4x4 grid world (undiscounted).
defaults:
  - override /env: grid_world
  - override /algo: sarsa_lambda
env:
  num_envs: 8
algo:
  gamma: 1.0
  lr: 0.1
  lambda_: 0.8
  trace: accumulating
  epsilon_start: 1.0
  epsilon_end: 0.1
  epsilon_decay_frames: 40000
collector:
  total_frames: 80000
logger:
  every_frames: 4000
checkpoint:
  every_frames: 40000
