# Tune the frontier planner's cost weights (hqcnbv tune --config this file).
# Tuning scenes only: T1-T3 and generated scenes from the tuning seed range 0-9999.
study: frontier
planner: frontier
scenes:
  - ../tuning_scenes/T1.yaml
  - ../tuning_scenes/T2.yaml
  - ../tuning_scenes/T3.yaml
  - gen:rooms:1
  - gen:maze:1
  - gen:clutter:1
seeds: [0]
max_views: 40
objective: {metric: coverage, views: 20}
space:
  potential_scale: {float: [0.5, 6.0]}
  gain_scale: {float: [0.0, 3.0]}
  heading: {choice: [gain, unknown]}
sampler: {seed: 0, startup_trials: 6, defaults_first: true}
