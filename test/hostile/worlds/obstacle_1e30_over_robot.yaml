obstacles:
  - {name: slab, x: 0, y: 0, size_x: 1.0e30, size_y: 1.0e30}
