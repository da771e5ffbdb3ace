# gusty.yaml with a differential-drive base: the robot block's drive, heading and max_turn_accel
# (and its comments); all else as there:
# the paper scene with gusts of sigma_w = 0.8 m/s per sqrt(s) on the true balloon.
name: gusty-differential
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
  turbulence: 0.8      # σ_w, m/s per √s, true balloon only
  softening: 1.0e-4    # m², floor on r²
obstacles:             # axis-aligned rectangles: centre and full size
  - {center: [2.0, 2.0], size: [0.4, 0.4]}
  - {center: [4.0, 2.0], size: [0.4, 0.4]}
  - {center: [2.0, 4.0], size: [0.4, 0.4]}
  - {center: [4.0, 4.0], size: [0.4, 0.4]}
robot:
  drive: differential       # a unicycle: forward and turning accelerations, no sideways motion
  base: [0.5, 0.5]
  heading: 0.0              # rad, the base's start heading (0 faces +x)
  joints: [0.785398, 2.8]   # θ1 from the heading, θ2 relative, rad
  base_radius: 0.25
  links: [0.5, 0.5]
  max_base_accel: 2.0       # m/s², forward
  max_turn_accel: 6.0       # rad/s², |d omega/dt|
  max_joint_accel: 6.0      # rad/s² per joint
balloon:
  radius: 0.125
  start: random             # or [x, y, vx, vy]
  restitution: 0.5          # of the balloon's contacts with obstacles and walls (no friction)
observation: {noise: 0.2}
catch_radius: 0.3
