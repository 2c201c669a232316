# @package _global_
# Policy iteration on the Cartoon Walker (gamma 0.9): the walking gait 1 2 3 7 4 8 12 13.
defaults:
  - override /env: cartoon_walker
  - override /algo: policy_iteration
algo:
  gamma: 0.9
eval:
  episodes: 10
  num_envs: 10
