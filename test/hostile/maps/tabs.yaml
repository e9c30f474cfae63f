name: t
nodes:
	- {name: Home, kind: home, x: 0, y: 0}
