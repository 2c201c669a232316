# @package _global_
# REINFORCE on Gymnasium's CartPole-v1: mean return >= 450 over the last 100 training episodes.
defaults:
  - override /env: cartpole
  - override /algo: reinforce
algo:
  hidden: [32]
  gamma: 0.99
  lr: 0.01
  episodes_per_update: 5
collector:
  total_frames: 500000
  frames_per_batch: 200
eval:
  episodes: 100
  num_envs: 10
  every_frames: 50000
  goal_on: train_last_100
  goal_return: 450.0
  stop_at_goal: true
checkpoint:
  every_frames: 100000
logger:
  every_frames: 5000
