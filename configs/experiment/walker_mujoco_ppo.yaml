# @package _global_
# PPO on the MuJoCo walker, the lecture's 4 discrete actions from the joint observations.
defaults:
  - override /env: walker_mujoco
  - override /algo: ppo
env:
  num_envs: 16
  observation: joints
algo:
  hidden: [64, 64]
  activation: tanh
  gamma: 0.99
  gae_lambda: 0.95
  lr: 3.0e-4
  epochs: 10
  minibatch_size: 256
  clip_epsilon: 0.2
  entropy_coeff: 0.01
  critic_coeff: 0.5
  max_grad_norm: 0.5
collector:
  total_frames: 100000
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
