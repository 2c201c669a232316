defaults:
  - tabular_schema
name: sarsa_lambda
