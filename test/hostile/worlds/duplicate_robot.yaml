robot: {x: 0, y: 0}
robot: {x: 5, y: 5}
