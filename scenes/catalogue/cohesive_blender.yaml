# Cohesive blender: the paddle blender (paddle_blender.yaml: impeller mesh
# at 30 rpm in a capped steel drum) with a cohesive powder. The beads stick
# through JKR cohesion (Hertz-Mindlin + JKR, EDEM form, force-laws.md 6.7):
# surface energy 5 J/m^2 between beads, 2 J/m^2 on steel. For beads of
# r = 4 mm (weight 6.6 mN) the bead-bead pull-off 1.5 pi gamma R* = 47 mN is
# about seven times the weight (a Bond number near 7: a cohesive, clumping
# bed, as a fine powder behaves, with beads coarse enough to simulate).
# Headline: the impeller torque (impeller_torque.png). Measured
# (2026-12-15): after the first 0.2 s the mean torque about z is -0.93 N m,
# against -0.25 N m for the same 2000 beads without cohesion
# (paddle_blender.yaml with --set particles.beads.fill.count=2000): the
# cohesive bed resists the blades 3.6 times as much. About 75 s on 2
# threads (JKR costs about 2.7 times a Hertz-Mindlin contact, see
# docs/accuracy.md). Scale with --set particles.beads.fill.count=...
grist: 1
name: cohesive blender
seed: 3
gravity: [0, 0, -9.81]
domain: {min: [-0.11, -0.11, -0.01], max: [0.11, 0.11, 0.13]}
time:
  duration: 0.6
  dt: auto
materials:
  - {name: glass, density: 2500, youngs_modulus: 3.0e7, poisson_ratio: 0.25}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.30}
interactions:
  - {materials: [glass, glass], law: jkr, surface_energy: 5.0, restitution: 0.5, friction: 0.4, rolling_friction: 0.01}
  - {materials: [glass, steel], law: jkr, surface_energy: 2.0, restitution: 0.5, friction: 0.3, rolling_friction: 0.01}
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
      count: 2000
output:
  every: 0.02
  log_every: 0.005
  plot: true
  plots:
    - {file: impeller_torque.png, y: [impeller_tz], y_label: "torque of the cohesive beads on the impeller about z (N m)"}
