name: hostile
nodes:
  - {name: Home, kind: home, x: 0, y: 0}
  - {name: D1, kind: destination, x: 1, y: 0, parent: Home, branch: forward, via: [[1000000.5, 0]]}
