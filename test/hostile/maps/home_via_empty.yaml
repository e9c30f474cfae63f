name: h
nodes:
  - {name: Home, kind: home, x: 0, y: 0, via: []}
  - {name: D1, kind: destination, x: 1, y: 0, parent: Home, branch: forward}
