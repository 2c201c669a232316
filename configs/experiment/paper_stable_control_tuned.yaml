# @package _global_
# rlpipe's own DQN on the paper's stable control: stay upright, slow and in the scene.
defaults:
  - override /env: lander
  - override /algo: dqn
env:
  task: stable_control
  num_envs: 16
  options:
    # rlpipe's own addition: +100 for ending the episode upright and slow at the time limit,
    # -100 for touching a boundary or running out of fuel.
    outcome_reward: 100.0
algo:
  hidden: [128, 128]
  gamma: 0.99
  lr: 5.0e-4
  batch_size: 128
  buffer_size: 100000
  n_step: 3
  updates_per_batch: 16
  tau: 0.005
  epsilon_start: 1.0
  epsilon_end: 0.01
  epsilon_anneal_frames: 30000
  compile: true
collector:
  total_frames: 300000
  frames_per_batch: 64
  init_random_frames: 2000
eval:
  test_episodes: 1000
  confirm_episodes: 1000
  episodes: 100
  num_envs: 100
  every_frames: 10000
  goal_success_rate: 0.97
  stop_at_goal: true
  video_episodes: 2
checkpoint:
  every_frames: 50000
logger:
  every_frames: 5000
