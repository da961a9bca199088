name: S3
description: Complex walls with surrounding obstacles in a 20 x 20 area
size: [20.0, 20.0]
resolution: 0.25
start: [3.0, 10.0, 0.0]
obstacles:
  # walls
  - rect: [6.0, 0.0, 6.5, 8.0]
  - rect: [6.0, 11.0, 6.5, 20.0]
  - rect: [13.5, 6.0, 14.0, 20.0]
  - rect: [6.5, 13.5, 11.0, 14.0]
  - rect: [14.0, 10.0, 17.0, 10.5]
  # obstacles
  - rect: [1.5, 2.0, 3.5, 4.0]
  - rect: [2.0, 15.0, 4.0, 17.5]
  - rect: [9.0, 3.0, 11.0, 5.0]
  - rect: [16.0, 2.0, 18.5, 4.0]
  - rect: [16.0, 15.0, 18.0, 18.0]
