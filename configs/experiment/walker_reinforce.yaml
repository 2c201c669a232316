# @package _global_
# REINFORCE on the Cartoon Walker: a greedy gait within 95% of policy iteration's return.
defaults:
  - override /env: cartoon_walker
  - override /algo: reinforce
env:
  num_envs: 10
  observation: one_hot
algo:
  hidden: [16]
  gamma: 0.9
  lr: 0.02
  episodes_per_update: 10
  entropy_coeff: 0.1
collector:
  total_frames: 100000
  frames_per_batch: 1000
eval:
  episodes: 10
  num_envs: 10
  every_frames: 1000
  goal_fraction: 0.95
  stop_at_goal: true
checkpoint:
  every_frames: 50000
logger:
  every_frames: 1000
