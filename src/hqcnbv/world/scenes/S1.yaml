name: S1
description: Surrounding obstacles in a 20 x 20 area
size: [20.0, 20.0]
resolution: 0.25
start: [10.0, 10.0, 0.0]
obstacles:
  - rect: [2.0, 2.0, 4.5, 4.0]
  - rect: [8.5, 1.0, 11.5, 3.0]
  - rect: [15.5, 2.0, 18.0, 5.0]
  - rect: [1.0, 8.5, 3.0, 11.5]
  - rect: [17.0, 8.0, 19.0, 12.0]
  - rect: [2.0, 15.5, 5.0, 18.0]
  - rect: [9.0, 17.0, 11.0, 19.0]
  - rect: [15.0, 15.0, 18.0, 17.5]
