# @package _global_
# Q-learning on the Mars rover (gamma 0.5); converges to the lecture's Q-table.
defaults:
  - override /env: mars_rover
  - override /algo: q_learning
env:
  num_envs: 8
  start: null
algo:
  gamma: 0.5
  lr: 0.5
  epsilon_start: 1.0
  epsilon_end: 0.2
  epsilon_decay_frames: 5000
collector:
  total_frames: 10000
logger:
  every_frames: 500
checkpoint:
  every_frames: 5000
eval:
  episodes: 10
  num_envs: 10
