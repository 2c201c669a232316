defaults:
  - tabular_schema
name: td0
