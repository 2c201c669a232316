# @package _global_
# DQN on the 6-state Mars rover (one-hot states, gamma 0.5): a Q-table within 5% of DP's.
defaults:
  - override /env: mars_rover
  - override /algo: dqn
env:
  num_envs: 8
  observation: one_hot
  start: null
algo:
  hidden: [32, 32]
  gamma: 0.5
  lr: 1.0e-3
  batch_size: 64
  buffer_size: 10000
  tau: 0.01
  updates_per_batch: 4
  epsilon_anneal_frames: 5000
  epsilon_end: 0.1
collector:
  total_frames: 20000
  frames_per_batch: 32
  init_random_frames: 500
eval:
  episodes: 10
  num_envs: 10
  every_frames: 5000
checkpoint:
  every_frames: 10000
logger:
  every_frames: 1000
