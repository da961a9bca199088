# Tune the greedy planner's candidate sampling and path cost (hqcnbv tune --config this file).
# Tuning scenes only: T1-T3 and generated scenes from the tuning seed range 0-9999 (checked by
# hqcnbv.experiments.splits.check_tuning_config before anything runs).
study: greedy
planner: greedy
scenes:
  - ../tuning_scenes/T1.yaml
  - ../tuning_scenes/T2.yaml
  - ../tuning_scenes/T3.yaml
  - gen:rooms:0
  - gen:maze:0
  - gen:clutter:0
seeds: [0, 1]
max_views: 40
objective: {metric: views_to, level: 0.9}
space:
  distance_weight: {float: [0.02, 5.0], log: true}
  n_candidates: {int: [16, 96], step: 16}
  n_headings: {choice: [8, 16, 24]}
  utility: {choice: [difference, exponential]}
sampler: {seed: 0, startup_trials: 8, defaults_first: true}
loop: {clearance: 0.25, stall_views: 10}
