defaults:
  - tabular_schema
name: q_learning
