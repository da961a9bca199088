name: T2
description: Tuning scene (not S1-S4) - a grid of pillars, 20 x 20
size: [20.0, 20.0]
resolution: 0.25
start: [2.0, 2.0, 0.785]
obstacles:
  - rect: [4.0, 4.0, 6.0, 6.0]
  - rect: [9.0, 4.0, 11.0, 6.0]
  - rect: [14.0, 4.0, 16.0, 6.0]
  - rect: [4.0, 9.0, 6.0, 11.0]
  - rect: [14.0, 9.0, 16.0, 11.0]
  - rect: [4.0, 14.0, 6.0, 16.0]
  - rect: [9.0, 14.0, 11.0, 16.0]
  - rect: [14.0, 14.0, 16.0, 16.0]
