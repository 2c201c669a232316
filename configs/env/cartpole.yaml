# Gymnasium's CartPole-v1 (500-step time limit) through TorchRL's GymEnv.
defaults:
  - gym_schema
name: gym
id: CartPole-v1
num_envs: 8
