defaults:
  - pqn_schema
name: pqn
