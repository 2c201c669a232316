# rlpipe 0.1.0, experiment lander_dqn
seed: 0
run_dir: runs/pretrained/lander_dqn
resume: null
threads: 1
device: cpu
env:
  name: lander
  task: land
  num_envs: 16
  continuous: false
  max_steps: null
  options: {}
algo:
  name: dqn
  hidden:
  - 128
  - 128
  activation: relu
  dueling: true
  gamma: 0.99
  loss: l2
  double_dqn: true
  optimizer: adam
  lr: 0.0005
  lr_end: 5.0e-05
  weight_decay: 0.0
  max_grad_norm: 10.0
  batch_size: 256
  updates_per_batch: 32.0
  buffer_size: 100000
  prioritized: false
  alpha: 0.6
  beta_start: 0.4
  n_step: 3
  target_update: soft
  tau: 0.005
  hard_update_period: 250
  epsilon_schedule: linear
  epsilon_start: 1.0
  epsilon_end: 0.01
  epsilon_anneal_frames: 50000
  epsilon_decay: 0.995
  train_on: replay
  on_nonfinite: stop
  compile: true
collector:
  total_frames: 600000
  frames_per_batch: 128
  init_random_frames: 5000
  workers: 1
  sync: true
  sync_every_batches: 1
  backend: local
  ray_address: null
eval:
  episodes: 100
  every_frames: 20000
  num_envs: 100
  test_episodes: 1000
  confirm_episodes: 1000
  video_episodes: 2
  goal_return: 250.0
  goal_success_rate: 0.97
  goal_on: eval
  stop_at_goal: true
  goal_fraction: null
checkpoint:
  every_frames: 50000
  keep: 3
  replay_buffer: false
logger:
  wandb:
    mode: disabled
    project: rlpipe
    entity: null
    group: null
    tags: []
  every_frames: 10000
  progress: auto
