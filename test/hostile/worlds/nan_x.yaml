walls:
  - {x: .NaN, y: 0, length: 1, thickness: 0.1}
