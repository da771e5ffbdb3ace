name: x
dt: -0.1
duration: 1e400
