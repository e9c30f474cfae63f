name: hostile
nodes:
  - {name: Home, kind: home, x: 0, y: 0}
  - {name: "D\e[31mred", kind: destination, x: 1, y: 0, parent: Home, branch: forward}
