robot: {x: 0.0, y: 0.0, yaw: 1.0e300}
