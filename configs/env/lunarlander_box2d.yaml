# Gymnasium's LunarLander-v3 (Box2D) through TorchRL's GymEnv.
defaults:
  - gym_schema
name: gym
id: LunarLander-v3
num_envs: 8
