# @package _global_
# Value iteration on the Mars rover (gamma 0.5): the lecture's Q-table.
defaults:
  - override /env: mars_rover
  - override /algo: value_iteration
algo:
  gamma: 0.5
eval:
  episodes: 10
  num_envs: 10
