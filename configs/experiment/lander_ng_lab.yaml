# @package _global_
# The lecture lab's DQN settings on the MuJoCo lander: solved = last 100 episodes average >= 200.
defaults:
  - override /env: lander
  - override /algo: dqn
env:
  num_envs: 1
algo:
  hidden: [64, 64]
  gamma: 0.995
  lr: 1.0e-3
  loss: l2
  double_dqn: false
  max_grad_norm: null
  batch_size: 64
  buffer_size: 100000
  updates_per_batch: 1
  target_update: soft
  tau: 1.0e-3
  epsilon_schedule: episode
  epsilon_start: 1.0
  epsilon_end: 0.01
  epsilon_decay: 0.995
collector:
  total_frames: 1000000
  frames_per_batch: 4
  init_random_frames: 64
eval:
  test_episodes: 1000
  confirm_episodes: 1000
  episodes: 100
  num_envs: 100
  every_frames: 50000
  goal_on: train_last_100
  goal_return: 200.0
  stop_at_goal: true
checkpoint:
  every_frames: 50000
logger:
  every_frames: 10000
