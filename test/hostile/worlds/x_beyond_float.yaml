robot: {x: 1.0e39, y: 0.0}
walls: []
