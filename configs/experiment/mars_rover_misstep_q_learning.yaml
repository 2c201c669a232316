# @package _global_
# Q-learning on the Mars rover with 10% missteps (decaying step size, gamma 0.5).
defaults:
  - override /env: mars_rover
  - override /algo: q_learning
env:
  num_envs: 8
  misstep_prob: 0.1
  start: null
algo:
  gamma: 0.5
  lr: 1.0
  lr_exponent: 0.7
  epsilon_start: 1.0
  epsilon_end: 0.3
  epsilon_decay_frames: 20000
collector:
  total_frames: 40000
logger:
  every_frames: 2000
checkpoint:
  every_frames: 20000
eval:
  episodes: 100
  num_envs: 100
