name: hostile
nodes:
  - {name: Home, kind: home, x: 0, y: 0}
  - {<<: {kind: destination}, name: D1, x: 1, y: 0, parent: Home, branch: left}
