defaults:
  - dqn_schema
name: dqn
