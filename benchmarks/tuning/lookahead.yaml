# Tune the lookahead formulation's weights (hqcnbv tune --config this file): the second view's
# weight gamma and the motion weight lambda_m of its pair cost, with the exact pair argmin as
# the solver (the circuit's decision is measured against that argmin, so the weights are tuned
# on the cost itself, not on the optimiser's noise).
# Tuning scenes only: T1-T3 and generated scenes from the tuning seed range 0-9999.
study: lookahead
planner: hqc
scenes:
  - ../tuning_scenes/T1.yaml
  - ../tuning_scenes/T2.yaml
  - ../tuning_scenes/T3.yaml
  - gen:rooms:2
  - gen:maze:2
  - gen:clutter:2
seeds: [0]
max_views: 40
objective: {metric: views_to, level: 0.9}
fixed: {formulation: lookahead, objective: {solver: exact}}
space:
  lookahead.gamma: {float: [0.0, 1.5]}
  objective.lambda_m: {float: [0.02, 0.6], log: true}
sampler: {seed: 0, startup_trials: 5, defaults_first: true}
loop: {clearance: 0.25, stall_views: 10}
