defaults:
  - tabular_schema
name: sarsa
