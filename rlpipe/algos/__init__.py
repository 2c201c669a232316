"""One module per algorithm family, each the whole visible loop: ``dqn`` (deep Q-learning),
``pqn`` (parallel Q-learning: Q(lambda) over many worlds, no replay, no target network),
``reinforce`` (the lecture's policy gradient), ``actor_critic`` (A2C, PPO), with ``on_policy``
holding what the two on-policy loops share; and ``registry``: ``ALGOS`` (algo.name -> the
family's loop and policy, the tabular runs included), the config checks an algorithm needs, and
``train_run``.

May import: rlpipe.parts, rlpipe.scale, rlpipe.tabular, rlpipe.run, rlpipe.config, rlpipe.envs.
"""
