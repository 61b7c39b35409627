# Chute wear: the conveyor transfer of conveyor_transfer.yaml (a belt with
# the moving-plane model throws a stream of gravel-like beads onto an
# imported chute liner, meshes/chute.obj, an open trough descending at 30
# degrees) with wear mapped on the liner (force-laws.md 6.3 and 6.4). The
# Archard constant W = 1e-7 1/Pa is an accelerated wear, about 1e5 times a
# hard steel's, so that half a second of flow wears a depth worth showing
# (about 20 micrometres): geometry.pvd holds the liner's per-triangle
# archard_depth, worn_volume, normal_energy, tangential_energy,
# cumulative_normal_force and cumulative_tangential_force (colour by
# archard_depth in ParaView), and its vertices move by the worn depth
# exaggerated 40 times (deform_scale: about 1 mm), so the worn shape shows
# too. At the end the most worn regions are ranked in wear_summary.csv, in
# the "wear" block of summary.json and on the console: the landing zone of
# the stream on the trough floor (near x = 0.33 m, z = -0.20 m) comes first,
# with small patches around it. About 20 s on 2 threads.
grist: 1
name: chute wear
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
    wear:
      archard_constant: 1.0e-7
      normal_energy: loading_only
      deform: true
      deform_scale: 40
      deform_interval: 0.02
      rank_by: archard_depth
      region_fraction: 0.3
      regions: 5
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
