# Search space of `rlpipe tune experiment=lunarlander_box2d_dqn` (rlpipe/config/tuning.py has
# the schema): around the preset's own values (lr 1e-3, batch 128, tau 0.005, 3-step returns,
# gamma 0.99, epsilon over 50k frames, two layers of 128).
algo.lr: {low: 2.0e-4, high: 3.0e-3, log: true}
algo.batch_size: {choices: [64, 128, 256]}
algo.tau: {low: 0.001, high: 0.02, log: true}
algo.n_step: {low: 1, high: 5}
algo.gamma: {low: 0.97, high: 0.995}
algo.epsilon_anneal_frames: {low: 10000, high: 60000, step: 10000}
algo.hidden: {choices: [[128, 128], [256, 256]]}
