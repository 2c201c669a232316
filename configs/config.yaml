# rlpipe's root config: the schema (rlpipe/config/schemas.py), the default groups, and the
# default experiment. `rlpipe train experiment=NAME key=value ...` picks and overrides.
defaults:
  - run_schema
  - env: lander
  - algo: dqn
  - _self_
  - experiment: lander_dqn
