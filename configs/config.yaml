# rlpipe's root config: the schema (rlpipe/config/schemas.py), the default groups, and the
# default experiment. `rlpipe train experiment=NAME key=value ...` picks and overrides.
defaults:
  - run_schema
  - env: mars_rover
  - algo: value_iteration
  - _self_
  - experiment: mars_rover_value_iteration
