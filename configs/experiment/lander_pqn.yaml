# @package _global_
# PQN (parallel Q-learning) on the MuJoCo lander (land): 128 worlds, no replay buffer, no target
# network. The goal (greedy mean >= 250 and >= 97% landed) is confirmed on 1000 fresh episodes
# before the run stops; the delivered policy is then tested on 1000 more.
defaults:
  - override /env: lander
  - override /algo: pqn
env:
  num_envs: 128
algo:
  hidden: [128, 128]
  layer_norm: true
  gamma: 0.99
  q_lambda: 0.65
  optimizer: radam
  lr: 5.0e-4
  lr_end: 0.0
  max_grad_norm: 10.0
  epochs: 2
  minibatch_size: 1024
  epsilon_start: 1.0
  epsilon_end: 0.05
  epsilon_anneal_frames: 200000
collector:
  total_frames: 1000000
  frames_per_batch: 4096
eval:
  test_episodes: 1000
  confirm_episodes: 1000
  episodes: 100
  num_envs: 100
  every_frames: 50000
  goal_return: 250.0
  goal_success_rate: 0.97
  stop_at_goal: true
  video_episodes: 2
checkpoint:
  every_frames: 200000
logger:
  every_frames: 20000
