walls:
  - {x: 0, y: 5, length: 1, thickness: 0.1, length: 2}
