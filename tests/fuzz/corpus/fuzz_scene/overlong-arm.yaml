name: paper
dt: 0.1                # s per tick
duration: 8.0          # s; T = duration/dt ticks; success is judged at the last tick
world: {size: [6.0, 6.0]}               # m, origin bottom-left, walls around
wind:
  center: [3.0, 3.0]
  phi: -1.0            # true φ; its sign sets the direction of rotation
  phi_noise: 0.2       # the robot is told φ + N(0, (phi_noise·|φ|)²)
  weights: {circular: 1.0, central: 1.2, obstacles: 1.2}
  friction: 0.3        # μ
  friction_law: paper  # paper | quadratic
  turbulence: 0.0      # σ_w, m/s per √s, true balloon only
  softening: 1.0e-4    # m², floor on r²
obstacles:             # axis-aligned rectangles: centre and full size
  - {center: [2.0, 2.0], size: [0.4, 0.4]}
  - {center: [4.0, 2.0], size: [0.4, 0.4]}
  - {center: [2.0, 4.0], size: [0.4, 0.4]}
  - {center: [4.0, 4.0], size: [0.4, 0.4]}
robot:
  base: [0.5, 0.5]
  joints: [0.785398, 2.8]   # θ1 absolute, θ2 relative, rad
  base_radius: 0.25
  links: [1e30, 0.5]
  max_base_accel: 2.0       # m/s² per axis
  max_joint_accel: 6.0      # rad/s² per joint
balloon:
  radius: 0.125
  start: random             # or [x, y, vx, vy]
  restitution: 0.5          # of the balloon's contacts with obstacles and walls (no friction)
observation: {noise: 0.2}
catch_radius: 0.3
