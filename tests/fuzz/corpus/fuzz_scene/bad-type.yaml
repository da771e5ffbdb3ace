name: x
dt: fast
