# Dense-bed benchmark with the box made of triangles: dense_bed_timed.yaml
# with its analytic box wall replaced by a mesh wall, the catalogue's
# tiled_box.stl (a 0.1 m cube centred at the origin, each face 20 x 20
# squares of 2 triangles, 4800 triangles of 5 mm, normals inward) moved by
# [0.05, 0.05, 0.05] to cover [0, 0.1]^3 like the box. Everything else (the
# settled packing, materials, law, dt, 10,000 steps) is the same, so the
# ratio of the two loop times is what the mesh wall costs against the
# analytic one (issue 3: at most 1.3x).
grist: 1
name: dense bed timed mesh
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
  - {name: box, type: mesh, file: ../../scenes/catalogue/meshes/tiled_box.stl, material: wall,
     translate: [0.05, 0.05, 0.05]}
particles:
  - {name: packed, material: beads, file: ../../build/bench/dense_bed/settle/final_particles.csv}
output: {every: 0, plot: false}
