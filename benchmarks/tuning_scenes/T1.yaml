name: T1
description: Tuning scene (not S1-S4) - two rooms joined by a doorway, scattered boxes, 20 x 20
size: [20.0, 20.0]
resolution: 0.25
start: [4.0, 6.0, 0.0]
obstacles:
  - rect: [9.5, 0.0, 10.0, 8.0]
  - rect: [9.5, 11.0, 10.0, 20.0]
  - rect: [2.0, 12.0, 5.0, 14.0]
  - rect: [13.0, 3.0, 15.0, 6.0]
  - rect: [15.5, 13.0, 18.0, 15.0]
  - rect: [5.5, 2.0, 7.0, 3.5]
