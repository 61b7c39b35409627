# Default scene of ./scripts/demo: two thousand (DEM-softened) glass beads tumbling in a
# steel drum (an analytic cylinder with end caps) turning at 0.5 rev/s about
# the horizontal y axis. Headline quantity: the bed's kinetic energy: a peak
# while the filled beads fall to the bottom (first 0.15 s), then a level of
# about 5 mJ once the bed rolls steadily.
grist: 1
name: rotating drum
seed: 42
gravity: [0, 0, -9.81]
domain: {min: [-0.08, -0.04, -0.08], max: [0.08, 0.04, 0.08]}
time:
  duration: 1.2
  dt: auto
materials:
  - {name: glass, density: 2500, youngs_modulus: 1.0e7, poisson_ratio: 0.25}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.30}
interactions:
  - {materials: [glass, glass], law: hertz_mindlin, restitution: 0.5, friction: 0.4, rolling_friction: 0.01}
  - {materials: [glass, steel], law: hertz_mindlin, restitution: 0.5, friction: 0.5, rolling_friction: 0.01}
walls:
  - name: drum
    type: cylinder
    material: steel
    center: [0, 0, 0]
    axis: [0, 1, 0]
    radius: 0.07
    length: 0.05
    caps: true
    motion:
      rotation: {axis: [0, 1, 0], point: [0, 0, 0], speed: 3.1416}
particles:
  - name: beads
    material: glass
    radius: {distribution: uniform, min: 2.3e-3, max: 2.7e-3}
    fill:
      region: {type: cylinder, center: [0, 0, 0], axis: [0, 1, 0], radius: 0.067, length: 0.048}
      count: 2000
output:
  every: 0.04
  log_every: 0.005
  plot: true
