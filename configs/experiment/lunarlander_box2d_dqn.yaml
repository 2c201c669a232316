# @package _global_
# DQN on Gymnasium's LunarLander-v3 (Box2D) through TorchRL: greedy mean >= 200 over 100 episodes.
defaults:
  - override /env: lunarlander_box2d
  - override /algo: dqn
env:
  num_envs: 8
algo:
  hidden: [256, 256]
  gamma: 0.99
  lr: 6.3e-4
  batch_size: 128
  buffer_size: 50000
  updates_per_batch: 8
  target_update: soft
  tau: 0.005
  epsilon_start: 1.0
  epsilon_end: 0.05
  epsilon_anneal_frames: 30000
collector:
  total_frames: 300000
  frames_per_batch: 32
  init_random_frames: 5000
eval:
  episodes: 100
  num_envs: 50
  every_frames: 20000
  goal_return: 200.0
checkpoint:
  every_frames: 50000
logger:
  every_frames: 5000
