# @package _global_
# Value iteration on the Mars rover with the lecture's 10% missteps (gamma 0.5).
defaults:
  - override /env: mars_rover
  - override /algo: value_iteration
env:
  misstep_prob: 0.1
algo:
  gamma: 0.5
eval:
  episodes: 100
  num_envs: 100
