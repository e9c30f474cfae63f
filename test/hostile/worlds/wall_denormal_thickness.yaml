walls:
  - {x: 0, y: 5, length: 1, thickness: 4.9e-324}
