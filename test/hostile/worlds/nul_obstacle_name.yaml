obstacles:
  - {name: "a\0b", x: 3, y: 0, size_x: 0.2, size_y: 0.2}
