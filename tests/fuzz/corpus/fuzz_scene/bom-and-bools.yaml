name: bom
world: {size: [0.0, 6]}
balloon: {start: random}
contacts: {base_wall: maybe}
