defaults:
  - finite_schema
name: cartoon_walker
max_steps: 100
