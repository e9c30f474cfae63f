, lenwalls:
  - {x: 0, y: 5, length: 1.0e20, thickness: 0.1}
