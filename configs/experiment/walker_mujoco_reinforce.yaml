# @package _global_
# REINFORCE on the MuJoCo walker, the lecture's softmax policy over 4 actions from the state index:
# a greedy return within 95% of policy iteration's on the estimated model (same episodes).
defaults:
  - override /env: walker_mujoco
  - override /algo: reinforce
env:
  num_envs: 16
  observation: index
  model_frames: 12800
algo:
  hidden: [16]
  gamma: 0.9
  lr: 0.05
  episodes_per_update: 8
  entropy_coeff: 0.2
collector:
  total_frames: 250000
  frames_per_batch: 400
eval:
  episodes: 20
  every_frames: 10000
  test_episodes: 100
  confirm_episodes: 100
  num_envs: 100
  goal_fraction: 0.95
  stop_at_goal: true
checkpoint:
  every_frames: 50000
logger:
  every_frames: 5000
