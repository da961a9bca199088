name: T3
description: Tuning scene (not S1-S4) - L-shaped inner wall and corner blocks, 20 x 20
size: [20.0, 20.0]
resolution: 0.25
start: [15.0, 15.0, 3.14]
obstacles:
  - rect: [5.0, 5.0, 15.0, 5.5]
  - rect: [5.0, 5.5, 5.5, 13.0]
  - rect: [0.0, 17.0, 3.0, 20.0]
  - rect: [17.0, 0.0, 20.0, 3.0]
  - rect: [9.0, 9.0, 12.0, 12.0]
  - rect: [16.0, 8.0, 18.5, 10.0]
