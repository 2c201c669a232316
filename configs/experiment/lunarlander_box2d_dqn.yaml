# @package _global_
# DQN on Gymnasium's LunarLander-v3 (Box2D) through TorchRL: greedy mean >= 200 over 100 episodes.
# Double DQN with 3-step returns, 0.5 updates per collected frame (32 per 64-frame batch).
defaults:
  - override /env: lunarlander_box2d
  - override /algo: dqn
env:
  num_envs: 8
algo:
  hidden: [128, 128]
  gamma: 0.99
  lr: 1.0e-3
  batch_size: 128
  buffer_size: 100000
  n_step: 3
  updates_per_batch: 32
  target_update: soft
  tau: 0.005
  epsilon_start: 1.0
  epsilon_end: 0.05
  epsilon_anneal_frames: 50000
  compile: true
collector:
  total_frames: 300000
  frames_per_batch: 64
  init_random_frames: 5000
eval:
  test_episodes: 1000
  confirm_episodes: 1000
  episodes: 100
  num_envs: 50
  every_frames: 10000
  goal_return: 200.0
  stop_at_goal: true
checkpoint:
  every_frames: 50000
logger:
  every_frames: 5000
