# The paper's world without obstacles: the balloon starts at a fixed state and only the walls are in
# the way. Shows the optional keys: isotropic drag instead of the paper's friction law, and the
# contact matrix (here the balloon passes through the robot's base, but the arm can still catch it).
name: open
dt: 0.1                # s per tick
duration: 10.0         # s: 100 ticks
world: {size: [6.0, 6.0]}
wind:
  center: [3.0, 3.0]
  phi: 1.0             # counter-clockwise
  phi_noise: 0.2
  weights: {circular: 1.0, central: 1.2, obstacles: 0.0}
  friction: 0.3
  friction_law: quadratic
  turbulence: 0.2
  softening: 1.0e-4
obstacles: []
robot:
  base: [0.5, 0.5]
  joints: [0.785398, 2.8]
  base_radius: 0.25
  links: [0.5, 0.5]
  max_base_accel: 2.0
  max_joint_accel: 6.0
balloon:
  radius: 0.125
  start: [4.5, 3.0, 0.0, 0.8]   # x, y (m), vx, vy (m/s)
  restitution: 0.5
observation: {noise: 0.2}
catch_radius: 0.3
contacts:
  base_obstacle: true
  base_wall: true
  base_balloon: false
  link_balloon: true
  balloon_obstacle: true
  balloon_wall: true
