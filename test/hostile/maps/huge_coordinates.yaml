name: hostile
nodes:
  - {name: Home, kind: home, x: -1.7e308, y: 1.7e308}
  - {name: D1, kind: destination, x: 1, y: 0, parent: Home, branch: forward}
