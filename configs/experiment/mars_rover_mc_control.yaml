# @package _global_
# First-visit Monte Carlo control (epsilon-soft) on the Mars rover (gamma 0.5).
defaults:
  - override /env: mars_rover
  - override /algo: mc_control
env:
  num_envs: 8
  start: null
algo:
  gamma: 0.5
  lr: 1.0
  lr_exponent: 0.7
  epsilon_start: 1.0
  epsilon_end: 0.1
  epsilon_decay_frames: 10000
collector:
  total_frames: 20000
logger:
  every_frames: 1000
checkpoint:
  every_frames: 10000
eval:
  episodes: 10
  num_envs: 10
