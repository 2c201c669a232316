defaults:
  - reinforce_schema
name: reinforce
