walls:
  - {x: 1, y: 0, length: 1, thickness: 0.1, yaw: -1.0e308}
