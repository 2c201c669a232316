# @package _global_
# The lecture lab's DQN settings on Gymnasium's LunarLander-v3 (Box2D), the lab's own env: solved = last 100 episodes average >= 200.
# Where rlpipe's defaults differ from the lab's code (docs/design.md, "The lecture lab, exactly"),
# the lab's are set here: the 1000-step time limit ends an episode as a termination (old gym's
# done), Keras' initial weights, and Keras' Adam epsilon.
defaults:
  - override /env: lunarlander_box2d
  - override /algo: dqn
env:
  num_envs: 1
  time_limit_terminates: true
algo:
  hidden: [64, 64]
  init: keras
  adam_eps: 1.0e-7
  gamma: 0.995
  lr: 1.0e-3
  loss: l2
  double_dqn: false
  max_grad_norm: null
  batch_size: 64
  buffer_size: 100000
  updates_per_batch: 1
  target_update: soft
  tau: 1.0e-3
  epsilon_schedule: episode
  epsilon_start: 1.0
  epsilon_end: 0.01
  epsilon_decay: 0.995
collector:
  total_frames: 1000000
  frames_per_batch: 4
  init_random_frames: 64
eval:
  test_episodes: 1000
  confirm_episodes: 1000
  episodes: 100
  num_envs: 100
  every_frames: 50000
  goal_on: train_last_100
  goal_return: 200.0
  stop_at_goal: true
checkpoint:
  every_frames: 50000
logger:
  every_frames: 10000
