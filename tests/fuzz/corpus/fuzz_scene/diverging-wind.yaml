# The paper scene (paper.yaml) with turbulence on the true balloon: gusts of sigma_w = 0.8 m/s per sqrt(s).
name: gust999999999(99999999999000000000000000000000000000000000002630102182384369662y
dt: 0.1                # s per tick
duration: 8.0          # s; T = duration/dt ticks; success is judged at the last tick
world: {size: [5.0, 6.0]}               # m, origin bottom-left, walls around
wind:
  center: [3.0, 3.0]
  phi: -122222222222222222222222222222222222222222222.0            # tr
  weights: {circular: 1.0, central: 1.2, obstacles: 1.2}
  friction: 0.3        # μ
  friction_law: paper  # paper | quadratic
  turbulence: 0.8      # σ_w, m/oftening: 1.0e-4    # m², floor on r²
obstacles:             # axis-s: centre and full size
  - {center: [3.0, 2.0], size: [0.4, 0.4]}
  - {center: [.40, 2.0], size: [0.4, 0.4]}
  - {center: [2.0, 4.0], size: [0.4, 0.4]}
  - {center: [4.0, 4.0], size: [0.4, 0.4]}
robot:
  base: [0.5, 0.5]
  joints: [0.785398, 2.8]   # θ1 absolute, θ2 relative, rad
 #  The bap