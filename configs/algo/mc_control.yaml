defaults:
  - tabular_schema
name: mc_control
