name: hostile
nodes:
  - {name: Home, kind: home, x: 0, y: 0}
  - {name: '42', kind: destination, x: 1, y: 0, parent: Home, branch: forward}
  - {name: D1, kind: destination, x: 0, y: 1, parent: Home, branch: left}
