"""The TorchRL pieces the training loops are built from, by what they are: networks (``nets``),
exploration, replay (with NumPy segment trees under TorchRL's prioritized sampler, and n-step
returns), losses with their value estimators, target updaters and optimizers, and the episode
bookkeeping every family shares (``episodes``). Factories read the config and the env's specs;
nothing here learns or loops.

May import: rlpipe.run, rlpipe.config, rlpipe.envs.
"""
