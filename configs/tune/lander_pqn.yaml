# Search space of `rlpipe tune experiment=lander_pqn` (rlpipe/config/tuning.py has the schema):
# the learning rate, lambda, the discount, the epochs and mini-batch over each rollout, the
# worlds (the rollout's length follows from collector.frames_per_batch) and how long epsilon
# takes to fall, around the preset's own values. Search on seeds 100 and up: seeds 0-4 are
# the benchmark's (bench.dqn_goals).
algo.lr: {low: 3.0e-4, high: 3.0e-3, log: true}
algo.q_lambda: {low: 0.3, high: 0.95}
algo.gamma: {low: 0.98, high: 0.999}
algo.epochs: {low: 2, high: 10}
algo.minibatch_size: {choices: [256, 512, 1024]}
env.num_envs: {choices: [64, 128, 256]}
algo.epsilon_anneal_frames: {low: 100000, high: 400000, step: 50000}
