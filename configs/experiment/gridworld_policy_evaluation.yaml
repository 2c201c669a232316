# @package _global_
# Iterative policy evaluation of the random policy on the 4x4 grid world (Sutton and Barto 4.1).
defaults:
  - override /env: grid_world
  - override /algo: policy_evaluation
algo:
  gamma: 1.0
  policy: random
  method: sweep
