# Dense-bed benchmark, stage 1: fill a 0.1 m cube at 35 % solids with
# monodisperse r = 1.5 mm beads and let them settle under gravity for 0.4 s.
# bench/dense_bed and bench/vs_liggghts run this once and cache the result in
# build/bench/dense_bed/settle/ (rerun only when this file changes).
grist: 1
name: dense bed settle
seed: 7
gravity: [0, 0, -9.81]
domain: {min: [-0.001, -0.001, -0.001], max: [0.101, 0.101, 0.101]}
time:
  duration: 0.4
  dt: 1.0e-5
materials:
  - {name: beads, density: 2500, youngs_modulus: 5.0e6, poisson_ratio: 0.45}
  - {name: wall, density: 7800, youngs_modulus: 5.0e6, poisson_ratio: 0.45}
interactions:
  - {materials: [beads, beads], law: hertz_mindlin, restitution: 0.3, friction: 0.5}
  - {materials: [beads, wall], law: hertz_mindlin, restitution: 0.3, friction: 0.5}
walls:
  - {name: box, type: box, material: wall, min: [0, 0, 0], max: [0.1, 0.1, 0.1]}
particles:
  - name: beads
    material: beads
    radius: 1.5e-3
    fill:
      region: {type: box, min: [0, 0, 0], max: [0.1, 0.1, 0.1]}
      solid_fraction: 0.35
output: {every: 0, plot: false}
