# @package _global_
# PPO on the MuJoCo walker with continuous joint targets (Box(-1, 1, (4,))) from the joints.
defaults:
  - override /env: walker_mujoco
  - override /algo: ppo
env:
  num_envs: 16
  observation: joints
  continuous: true
algo:
  hidden: [64, 64]
  activation: tanh
  gamma: 0.99
  gae_lambda: 0.95
  lr: 3.0e-4
  epochs: 10
  minibatch_size: 256
  clip_epsilon: 0.2
  entropy_coeff: 0.0
  critic_coeff: 0.5
  max_grad_norm: 0.5
  init_log_std: -0.5
collector:
  total_frames: 200000
  frames_per_batch: 2048
eval:
  episodes: 20
  every_frames: 10240
  test_episodes: 100
  num_envs: 100
checkpoint:
  every_frames: 51200
logger:
  every_frames: 4096
