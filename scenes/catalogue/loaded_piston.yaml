# Load-controlled press: the compression rig's cylinder and bed, with the
# lid (meshes/lid_disc.stl) now a free, dynamic Bullet body: a steel disc
# (mass from the mesh volume and the density) on a vertical slider joint,
# pushed down by its weight plus an applied 30 N, lowered by a dashpot on the
# slider (300 N s/m, which carries nothing once the lid is at rest). It settles onto the bed and
# comes to rest where the bed carries the load: the beads' force on the lid
# (walls.csv lid_fz) settles at m g + 30 N, plotted with the lid height to
# piston_force.png and piston_height.png. Scale with --set
# walls.lid.body.force=[0,0,-100] or the bed size.
grist: 1
name: loaded piston
seed: 5
gravity: [0, 0, -9.81]
domain: {min: [-0.06, -0.06, -0.01], max: [0.06, 0.06, 0.16]}
time:
  duration: 1.2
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
    translate: [0, 0, 0.085]
    material: steel
    body:
      kind: dynamic
      density: 7800
      force: [0, 0, -30]
      joint: {type: slider, axis: [0, 0, 1], damping: 300}   # a dashpot: lowers it gently, no force at rest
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
    - {file: piston_force.png, y: [lid_fz], y_label: "force of the beads on the piston (N)"}
    - {file: piston_height.png, y: [lid_z], y_label: "piston centre height (m)"}
