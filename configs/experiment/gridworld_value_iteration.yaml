# @package _global_
# Value iteration on the 4x4 grid world (undiscounted): the optimal values -1, -2, -3.
defaults:
  - override /env: grid_world
  - override /algo: value_iteration
algo:
  gamma: 1.0
