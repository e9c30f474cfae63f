name: m
nodes: {Home: {kind: home}}
