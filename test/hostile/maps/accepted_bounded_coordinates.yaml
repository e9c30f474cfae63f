name: hostile
nodes:
  - {name: Home, kind: home, x: -1e6, y: 1e6}
  - {name: D1, kind: destination, x: 1e6, y: -1e6, parent: Home, branch: forward, via: [[1e6, -1e6]]}
