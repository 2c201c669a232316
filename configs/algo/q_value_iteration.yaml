defaults:
  - dp_schema
name: q_value_iteration
