name: a
nodes: &n
  - {name: Home, kind: home, x: 0, y: 0}
  - *n
