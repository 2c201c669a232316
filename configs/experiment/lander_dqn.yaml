# @package _global_
# DQN on the MuJoCo lander (land). The goal (greedy mean >= 250 and >= 97% landed) is confirmed
# on 1000 fresh episodes before the run stops; the delivered policy is then tested on 1000 more.
defaults:
  - override /env: lander
  - override /algo: dqn
env:
  num_envs: 16
algo:
  hidden: [128, 128]
  dueling: true
  # L2, not Huber: crashes and rests end episodes with -100 / +100, and Huber's gradient (at
  # most 1 per sample) fits those terminal values slowly; seed 1 plateaued at 72 % landed in
  # 600k frames with Huber and met the goal at 340k with L2 (a single-seed comparison, made
  # while the preset was tuned; no benchmark section holds it).
  loss: l2
  gamma: 0.99
  lr: 5.0e-4
  lr_end: 5.0e-5
  batch_size: 256
  buffer_size: 100000
  n_step: 3
  updates_per_batch: 32
  target_update: soft
  tau: 0.005
  epsilon_start: 1.0
  epsilon_end: 0.01
  epsilon_anneal_frames: 50000
  compile: true
collector:
  total_frames: 600000
  frames_per_batch: 128
  init_random_frames: 5000
eval:
  test_episodes: 1000
  confirm_episodes: 1000
  episodes: 100
  num_envs: 100
  every_frames: 20000
  # the bar: at 200 / 95% the runs stopped with policies that test at 95-97 %
  goal_return: 250.0
  goal_success_rate: 0.97
  stop_at_goal: true
  video_episodes: 2
checkpoint:
  every_frames: 50000
logger:
  every_frames: 10000
