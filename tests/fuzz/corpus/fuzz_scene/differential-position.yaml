# A differential base with a heading and a turning limit of its own, sensed by position only.
name: differential
dt: 0.1
duration: 4.0
world: {size: [5.0, 4.0]}
obstacles:
  - {center: [2.5, 2.0], size: [0.5, 0.5]}
robot:
  drive: differential
  base: [1.0, 1.0]
  heading: -1.5707963267948966
  joints: [0.5, 1.2]
  max_base_accel: 1.5
  max_turn_accel: 4.0
balloon: {start: [4.0, 3.0, 0.0, -0.2]}
observation: {noise: 0.1, measures: position}
contacts: {base_wall: false}
