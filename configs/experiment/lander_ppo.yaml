# @package _global_
# PPO (clipped, GAE) on the MuJoCo lander (land): greedy mean >= 200 and >= 95% landed.
defaults:
  - override /env: lander
  - override /algo: ppo
env:
  num_envs: 16
algo:
  hidden: [64, 64]
  activation: tanh
  gamma: 0.999
  gae_lambda: 0.98
  lr: 3.0e-4
  epochs: 10
  minibatch_size: 256
  clip_epsilon: 0.2
  entropy_coeff: 0.01
  critic_coeff: 0.5
  max_grad_norm: 0.5
collector:
  total_frames: 2000000
  frames_per_batch: 8192
eval:
  test_episodes: 1000
  confirm_episodes: 1000
  episodes: 100
  num_envs: 100
  every_frames: 65536
  goal_return: 200.0
  goal_success_rate: 0.95
  stop_at_goal: true
  video_episodes: 2
checkpoint:
  every_frames: 262144
logger:
  every_frames: 16384
