lamps: [1,
nodes: []
