# Search space of `rlpipe tune experiment=lander_dqn` (rlpipe/config/tuning.py has the schema):
# the learning rate, the mini-batch, the target network's pace, the n-step return, the
# discount and how long epsilon takes to fall, around the preset's own values (5e-4, 256,
# 0.005, 3, 0.99, 50k frames).
algo.lr: {low: 1.0e-4, high: 2.0e-3, log: true}
algo.batch_size: {choices: [64, 128, 256]}
algo.tau: {low: 0.001, high: 0.02, log: true}
algo.n_step: {low: 1, high: 5}
algo.gamma: {low: 0.97, high: 0.995}
algo.epsilon_anneal_frames: {low: 10000, high: 60000, step: 10000}
