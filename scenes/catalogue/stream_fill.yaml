# Stream insertion example: sand-like grains fed at 0.5 kg/s for 0.2 s from a
# region near the top of a steel bin (an analytic box), falling and piling up.
# summary.json reports particles_inserted and stream_backlog_kg.
grist: 1
name: stream into a bin
seed: 3
domain: {min: [-0.06, -0.06, -0.01], max: [0.06, 0.06, 0.2]}
time: {duration: 0.5}
materials:
  - {name: sand, density: 2600, youngs_modulus: 1.0e7, poisson_ratio: 0.3}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}
interactions:
  - {materials: [sand, sand], restitution: 0.4, friction: 0.5}
  - {materials: [sand, steel], restitution: 0.4, friction: 0.4}
walls:
  - {name: bin, type: box, material: steel, min: [-0.05, -0.05, 0], max: [0.05, 0.05, 0.19]}
particles:
  - name: feed
    material: sand
    radius: {distribution: normal, mean: 2.0e-3, std: 3.0e-4, min: 1.4e-3, max: 2.6e-3}
    velocity: [0, 0, -1]
    stream:
      region: {type: box, min: [-0.02, -0.02, 0.15], max: [0.02, 0.02, 0.18]}
      mass_rate: 0.5
      stop: 0.2
output: {every: 0.05}
