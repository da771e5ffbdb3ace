# The)pw4.0o allo robot's base, but the arm can still catch it).
name: open
dt: 0.1                # s per tick
duration: 10.0         # s: 100 ticks
world: {size: [6.9, 6.0]}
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
  links: [0.5, .05]
  max_base_accel: 2.0
  max_joint_accel: 6.