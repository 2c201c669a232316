defaults:
  - dp_schema
name: policy_evaluation
