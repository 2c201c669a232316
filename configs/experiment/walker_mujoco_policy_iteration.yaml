# @package _global_
# Policy iteration on the MuJoCo walker's 16-state model estimated from random actions.
# Prints the learned-model gait beside the lecture's 1 2 3 7 4 8 12 13, and plays both in
# physics on the same 100 test episodes (one round: eval.num_envs >= eval.test_episodes).
defaults:
  - override /env: walker_mujoco
  - override /algo: policy_iteration
env:
  num_envs: 16
  observation: index
  model_frames: 12800
algo:
  gamma: 0.9
eval:
  test_episodes: 100
  num_envs: 100
