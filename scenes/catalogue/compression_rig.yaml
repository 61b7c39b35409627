# Confined compression rig (the test of shared/seeds/003: a cylinder filled
# by settling, its lid driven down at constant speed to a target force, then
# back up). The lid is an imported disc mesh (meshes/lid_disc.stl, r = 49 mm,
# 10 mm thick) held by a kinematic Bullet body; it waits above the bed while
# the beads settle (motion.start), descends at 50 mm/s until the beads push
# back with 60 N, then rises at the same speed. Headline: lid force against
# lid position (walls.csv columns lid_z, lid_fz), plotted to
# lid_force_vs_position.png. Elastic Hertz-Mindlin beads spring back:
# loading and unloading curves nearly coincide. Scale with
# --set particles.beads.fill.count=... and the radius.
grist: 1
name: compression rig
seed: 5
gravity: [0, 0, -9.81]
domain: {min: [-0.06, -0.06, -0.01], max: [0.06, 0.06, 0.16]}
time:
  duration: 1.6
  dt: auto
materials:
  - {name: beads, density: 2500, youngs_modulus: 1.0e7, poisson_ratio: 0.25}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.30}
interactions:
  - {materials: [beads, beads], law: hertz_mindlin, restitution: 0.3, friction: 0.5}
  - {materials: [beads, steel], law: hertz_mindlin, restitution: 0.3, friction: 0.3}
walls:
  - name: cylinder
    type: cylinder
    material: steel
    center: [0, 0, 0.075]
    axis: [0, 0, 1]
    radius: 0.05
    length: 0.15
    caps: false
  - name: floor
    type: plane
    material: steel
    point: [0, 0, 0]
    normal: [0, 0, 1]
  - name: lid
    type: mesh
    file: meshes/lid_disc.stl
    translate: [0, 0, 0.09]
    material: steel
    body: {kind: kinematic}
    motion:
      velocity: [0, 0, -0.05]
      start: 0.35
      reverse_at_force: 60
particles:
  - name: beads
    material: beads
    radius: {distribution: uniform, min: 2.7e-3, max: 3.3e-3}
    fill:
      region: {type: cylinder, center: [0, 0, 0.043], axis: [0, 0, 1], radius: 0.047, length: 0.08}
      count: 1200
output:
  every: 0.02
  log_every: 0.002
  plot: true
  plots:
    - {file: lid_force_vs_position.png, x: lid_z, y: [lid_fz], title: "compression rig: lid force against lid position", y_label: "force of the beads on the lid (N)"}
    - {file: lid_force.png, x: time, y: [lid_fz], y_label: "force of the beads on the lid (N)"}
