# Conveyor transfer: a belt (meshes/belt.obj, a flat 0.42 m x 0.12 m surface
# with the moving-plane model: a conveyor_velocity of 1.5 m/s along +x that
# exists only in the contact law, force-laws.md 6.10) carries a stream of
# gravel-like beads and throws them off its end onto an imported chute
# (meshes/chute.obj, an open trough descending at 30 degrees). Headline: the
# impact map on the chute: geometry.pvd holds the chute's per-triangle
# normal_impulse (N s, accumulated) and pressure; colour by normal_impulse
# in ParaView. The chute's load over time is plotted to chute_load.png.
# Scale up with --set particles.feed.stream.mass_rate=... or a longer run.
grist: 1
name: conveyor transfer
seed: 9
gravity: [0, 0, -9.81]
domain: {min: [-0.45, -0.12, -0.3], max: [0.5, 0.12, 0.25]}
time:
  duration: 0.8
  dt: auto
materials:
  - {name: gravel, density: 2600, youngs_modulus: 2.0e7, poisson_ratio: 0.25}
  - {name: rubber, density: 1100, youngs_modulus: 1.0e7, poisson_ratio: 0.45}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.30}
interactions:
  - {materials: [gravel, gravel], law: hertz_mindlin, restitution: 0.4, friction: 0.6, rolling_friction: 0.05}
  - {materials: [gravel, rubber], law: hertz_mindlin, restitution: 0.3, friction: 0.8, rolling_friction: 0.05}
  - {materials: [gravel, steel], law: hertz_mindlin, restitution: 0.4, friction: 0.4, rolling_friction: 0.05}
walls:
  - name: belt
    type: mesh
    file: meshes/belt.obj
    translate: [0, 0, 0.1]
    material: rubber
    conveyor_velocity: [1.5, 0, 0]
  - name: chute
    type: mesh
    file: meshes/chute.obj
    translate: [0.12, 0, -0.08]
    material: steel
particles:
  - name: feed
    material: gravel
    radius: {distribution: uniform, min: 3.0e-3, max: 4.0e-3}
    velocity: [0.5, 0, -0.5]
    stream:
      region: {type: box, min: [-0.39, -0.04, 0.11], max: [-0.31, 0.04, 0.14]}
      mass_rate: 1.0
      stop: 0.5
output:
  every: 0.02
  log_every: 0.004
  plot: true
  plots:
    - {file: chute_load.png, y: [chute_fz, chute_fx], y_label: "force of the gravel on the chute (N)"}
