# @package _global_
# PQN (parallel Q-learning) on the MuJoCo lander (land): 128 worlds, no replay buffer, no target
# network. The goal (greedy mean >= 250 and >= 97% landed) is confirmed on 1000 fresh episodes
# before the run stops; the delivered policy is then tested on 1000 more. Tuned on seeds 100
# to 104 only (bench/results.md, pqn_tuning and study_lander_pqn): lambda 0.9 and many
# mini-batches of 256 per rollout (8 epochs: 128 per rollout; 4 epochs landed 85-93% on seeds
# 0-2, 4 and 102) were what made the landings precise; gamma 0.995 against 0.99 confirmed the
# goal on 4 of seeds 100-104 against 3 (test landed >= 97% on 4 against 2), at a median 504k
# frames against 803k. The policy average and per-world epsilon did no better. 16 epochs (256
# mini-batches per rollout) met the goal on 5 of seeds 100-104 at a median 401k frames, against
# 4 of 5 for 8 epochs (504k) and 12 epochs (seed 104: mean 248.6): study_lander_pqn_epochs.
defaults:
  - override /env: lander
  - override /algo: pqn
env:
  num_envs: 128
algo:
  hidden: [128, 128]
  layer_norm: true
  gamma: 0.995
  q_lambda: 0.9
  optimizer: radam
  lr: 1.0e-3
  lr_end: 0.0
  max_grad_norm: 10.0
  epochs: 16
  minibatch_size: 256
  epsilon_start: 1.0
  epsilon_end: 0.01
  epsilon_anneal_frames: 300000
collector:
  # 4096 frames: a rollout of 32 steps in each of the 128 worlds
  total_frames: 1000000
  frames_per_batch: 4096
eval:
  test_episodes: 1000
  confirm_episodes: 1000
  episodes: 100
  num_envs: 100
  every_frames: 100000
  goal_return: 250.0
  goal_success_rate: 0.97
  stop_at_goal: true
  video_episodes: 2
checkpoint:
  every_frames: 200000
logger:
  every_frames: 20480
