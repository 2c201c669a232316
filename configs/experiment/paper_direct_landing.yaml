# @package _global_
# The paper's direct-landing agent as published: {6,4,6} net, Adadelta, gamma 0.9, delta rewards.
defaults:
  - override /env: lander
  - override /algo: dqn
env:
  task: direct_landing
  num_envs: 16
  options:
    delta_reward: true
algo:
  hidden: [6, 4, 6]
  gamma: 0.9
  optimizer: adadelta
  lr: 1.0
  loss: l2
  double_dqn: false
  max_grad_norm: null
  train_on: episode_end
  batch_size: 1
  buffer_size: 1
  target_update: hard
  hard_update_period: 1
  epsilon_start: 1.0
  epsilon_end: 0.05
  epsilon_anneal_frames: 50000
collector:
  total_frames: 200000
  frames_per_batch: 64
eval:
  test_episodes: 1000
  confirm_episodes: 1000
  episodes: 100
  num_envs: 100
  every_frames: 20000
  video_episodes: 2
checkpoint:
  every_frames: 50000
logger:
  every_frames: 5000
