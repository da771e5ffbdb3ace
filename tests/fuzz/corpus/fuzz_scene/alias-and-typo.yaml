robot: &r {base: [0.5, 0.5]}
balloon: *r
obstacles: [{center: [1, 1], size: [0.5, 0.5]}, {centre: [2, 2]}]
