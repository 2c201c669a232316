# @package _global_
# A2C (GAE, one step per batch) on the MuJoCo lander (land): PPO's goal, for comparison.
defaults:
  - override /env: lander
  - override /algo: a2c
env:
  num_envs: 16
algo:
  hidden: [64, 64]
  activation: tanh
  gamma: 0.99
  gae_lambda: 0.95
  lr: 7.0e-4
  entropy_coeff: 0.01
  critic_coeff: 0.5
  max_grad_norm: 0.5
  normalize_advantage: true
collector:
  total_frames: 3000000
  frames_per_batch: 256
eval:
  test_episodes: 1000
  confirm_episodes: 1000
  episodes: 100
  num_envs: 100
  every_frames: 100000
  goal_return: 200.0
  goal_success_rate: 0.95
  stop_at_goal: true
  video_episodes: 2
checkpoint:
  every_frames: 500000
logger:
  every_frames: 20000
