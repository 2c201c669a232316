# @package _global_
# rlpipe's own DQN on the paper's direct landing: goal >= 97% successful landings, confirmed on 1000 fresh episodes.
defaults:
  - override /env: lander
  - override /algo: dqn
env:
  task: direct_landing
  num_envs: 16
  options:
    # The plain reward pays every step near the ground, so hovering beats touching down; the
    # paper's deltas telescope to R(touchdown) - R(start), which pays for a soft landing.
    delta_reward: true
    # rlpipe's own additions: +100 for a soft touchdown, -100 for a crash, leaving the scene or
    # the time limit; -0.05 per step, so that hovering cannot put off the -100 (with gamma 0.99
    # a -100 at the time limit is worth almost nothing at the start); and potential-based
    # shaping towards the ground, slow and upright (start potential about -100).
    # At -0.3 per step the agent learned to fall fast and brake late: 78 % of its failures
    # touched down at 30-65 px/s, upright and with |vx| in the limit.
    outcome_reward: 100.0
    time_penalty: 0.05
    landing_shaping: 20.0
algo:
  hidden: [128, 128]
  # L2, not Huber: every episode ends in a +-100 outcome, and Huber's gradient (at most 1 per
  # sample) left those terminal values unfitted. Q-values 160 above their targets there let
  # "fall and brake at the last moment" look as good as a landing, and runs collapsed into it.
  loss: l2
  gamma: 0.99
  lr: 5.0e-4
  batch_size: 128
  buffer_size: 100000
  n_step: 3
  updates_per_batch: 16
  tau: 0.005
  epsilon_start: 1.0
  epsilon_end: 0.01
  # Exploration over the first 100k frames, not 30k: with epsilon at 0.01 from 30k frames on,
  # seed 1 hovered to the time limit from 60k to 170k frames before it landed again (results.md,
  # diagnose_direct_landing_seed1). On tuning seeds 100 to 104 both met the goal on 5 of 5, at a
  # median 140k frames against 230k (study_direct_landing).
  epsilon_anneal_frames: 100000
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
