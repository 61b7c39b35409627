# Dense-bed benchmark, stage 2: the timed run. Starts from the packing that
# dense_bed_settle.yaml produced (cached by the bench scripts in
# build/bench/dense_bed/settle/, path relative to this folder) and runs exactly
# 10,000 steps: duration = 10000 x dt = 0.1 s. Same materials, contact law and
# box as the settle stage and as the LIGGGHTS deck bench/vs_liggghts writes.
grist: 1
name: dense bed timed
seed: 7
gravity: [0, 0, -9.81]
domain: {min: [-0.001, -0.001, -0.001], max: [0.101, 0.101, 0.101]}
time:
  duration: 0.1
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
  - {name: packed, material: beads, file: ../../build/bench/dense_bed/settle/final_particles.csv}
output: {every: 0, plot: false}
