obstacles: {name: a}
