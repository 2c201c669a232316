defaults:
  - finite_schema
name: mars_rover
