defaults:
  - finite_schema
name: grid_world
