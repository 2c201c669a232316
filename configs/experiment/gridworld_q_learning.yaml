# @package _global_
# Q-learning on the 4x4 grid world (undiscounted).
defaults:
  - override /env: grid_world
  - override /algo: q_learning
env:
  num_envs: 8
algo:
  gamma: 1.0
  lr: 0.5
  epsilon_start: 1.0
  epsilon_end: 0.1
  epsilon_decay_frames: 20000
collector:
  total_frames: 30000
logger:
  every_frames: 2000
checkpoint:
  every_frames: 15000
