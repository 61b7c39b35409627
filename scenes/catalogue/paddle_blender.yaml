# Paddle blender: an imported impeller mesh (meshes/paddle_impeller.stl,
# binary STL in metres: a hub and four flat blades reaching r = 85 mm, used
# at scale 0.9 so the blades clear the floor by more than a bead) turns
# about the vertical axis at 30 rpm inside a steel drum (analytic cylinder,
# r = 0.1 m, 0.12 m tall, capped), stirring a bed of 3000 glass beads.
# Headline quantity: the torque the beads put on the impeller about its
# axis (walls.csv column impeller_tz), plotted to impeller_torque.png.
# Scale up with --set particles.beads.fill.count=20000 (and a smaller
# radius), or a longer time.duration.
grist: 1
name: paddle blender
seed: 3
gravity: [0, 0, -9.81]
domain: {min: [-0.11, -0.11, -0.01], max: [0.11, 0.11, 0.13]}
time:
  duration: 1.0
  dt: auto
materials:
  - {name: glass, density: 2500, youngs_modulus: 3.0e7, poisson_ratio: 0.25}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.30}
interactions:
  - {materials: [glass, glass], law: hertz_mindlin, restitution: 0.5, friction: 0.4, rolling_friction: 0.01}
  - {materials: [glass, steel], law: hertz_mindlin, restitution: 0.5, friction: 0.3, rolling_friction: 0.01}
walls:
  - name: drum
    type: cylinder
    material: steel
    center: [0, 0, 0.06]
    axis: [0, 0, 1]
    radius: 0.1
    length: 0.12
    caps: true
  - name: impeller
    type: mesh
    file: meshes/paddle_impeller.stl
    scale: 0.9            # blades to r = 76.5 mm, 99 mm tall: 11 mm clear of the floor
    translate: [0, 0, 0.0605]
    material: steel
    motion:
      rotation: {axis: [0, 0, 1], point: [0, 0, 0], speed: 3.1416}
particles:
  - name: beads
    material: glass
    radius: {distribution: uniform, min: 3.6e-3, max: 4.4e-3}
    fill:
      region: {type: cylinder, center: [0, 0, 0.06], axis: [0, 0, 1], radius: 0.095, length: 0.11}
      count: 3000
output:
  every: 0.02
  log_every: 0.005
  plot: true
  plots:
    - {file: impeller_torque.png, y: [impeller_tz], y_label: "torque of the beads on the impeller about z (N m)"}
