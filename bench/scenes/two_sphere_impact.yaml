# Step-overhead benchmark (bench/step_overhead): two spheres meeting head-on
# at 1 m/s, no gravity, no walls. With two particles the step's own work is a
# few hundred instructions, so what bench/step_overhead measures per step is
# the engine's fixed cost (loop bookkeeping, parallel regions, checks). The
# same case runs in LIGGGHTS from the deck bench/step_overhead writes. The
# spheres' positions and velocities are in two_sphere_impact.csv, which both
# codes read (a CSV cannot carry this comment). After the impact each sphere
# moves at 0.15 m/s, so the 0.1 m domain keeps both for 0.3 s (3e5 steps). The
# domain is small because LIGGGHTS bins the whole box at every rebuild.
grist: 1
name: two sphere impact
seed: 1
gravity: [0, 0, 0]
domain: {min: [-0.05, -0.05, -0.05], max: [0.05, 0.05, 0.05]}
time:
  duration: 0.2
  dt: 1.0e-6
materials:
  - {name: beads, density: 2500, youngs_modulus: 5.0e6, poisson_ratio: 0.45}
interactions:
  - {materials: [beads, beads], law: hertz_mindlin, restitution: 0.3, friction: 0.5}
particles:
  - {name: pair, material: beads, file: two_sphere_impact.csv}
output: {every: 0, log_every: 1.0, plot: false}
