defaults:
  - dp_schema
name: value_iteration
