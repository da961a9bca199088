name: S2
description: Central obstacle in a 20 x 20 area
size: [20.0, 20.0]
resolution: 0.25
start: [3.0, 3.0, 0.785398]
obstacles:
  - rect: [7.0, 7.0, 13.0, 13.0]
