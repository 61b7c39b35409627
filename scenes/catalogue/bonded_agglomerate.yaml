# A bonded agglomerate crushed by a press (force-laws.md 6.5, Potyondy &
# Cundall bonds in EDEM's form). About 800 rock grains (r = 0.9 to 1.1 mm)
# are filled into a 22 mm cube resting on a steel floor; at t = 2 ms every
# pair whose contact-radius spheres (1.25 x the radius) overlap is bonded,
# which turns the loose fill into one solid lump (about 1800 bonds). From
# t = 5 ms a flat steel lid descends at 0.25 m/s and crushes the lump (it
# would return if the grains ever pushed back with 300 N). Headline: bonds
# broken over time (series.csv column bonds_broken, plotted to
# broken_bonds.png; about 1000 of 1800 by t = 60 ms) and the lid force
# (lid_force.png); bonds.pvd shows the intact bonds coloured by utilisation.
# The bonds set the time step (dt auto: 1/40 of the bond half period).
# Scale with --set particles.grains.fill.count=... .
grist: 1
name: bonded agglomerate
seed: 3
gravity: [0, 0, -9.81]
domain: {min: [-0.04, -0.04, -0.01], max: [0.04, 0.04, 0.05]}
time:
  duration: 0.06
  dt: auto
materials:
  - {name: rock, density: 2500, youngs_modulus: 5.0e7, poisson_ratio: 0.25}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.30}
interactions:
  - materials: [rock, rock]
    law: hertz_mindlin
    restitution: 0.3
    friction: 0.5
    bond:
      radius_ratio: 0.8            # R_B = 0.8 min(R_i, R_j)
      contact_radius_ratio: 1.25   # bonded when |d| < 1.25 (R_i + R_j) at formation
      normal_stiffness: 1.0e10     # S_n, N/m^3
      shear_stiffness: 4.0e9       # S_t, N/m^3
      normal_strength: 3.0e5       # sigma_max, Pa
      shear_strength: 3.0e5        # tau_max, Pa
      formation_time: 0.002        # t_bond, s
  - {materials: [rock, steel], law: hertz_mindlin, restitution: 0.3, friction: 0.3}
walls:
  - name: floor
    type: plane
    material: steel
    point: [0, 0, 0]
    normal: [0, 0, 1]
  - name: lid
    type: plane
    material: steel
    point: [0, 0, 0.024]
    normal: [0, 0, -1]
    motion:
      velocity: [0, 0, -0.25]
      start: 0.005
      reverse_at_force: 300
particles:
  - name: grains
    material: rock
    radius: {distribution: uniform, min: 0.9e-3, max: 1.1e-3}
    fill:
      region: {type: box, min: [-0.011, -0.011, 0.0], max: [0.011, 0.011, 0.022]}
      count: 800
output:
  every: 0.005
  log_every: 0.0005
  plot: true
  plots:
    - {file: broken_bonds.png, x: time, y: [bonds_broken], title: "bonded agglomerate: bonds broken over time", y_label: "broken bonds"}
    - {file: lid_force.png, x: time, y: [lid_fz], y_label: "force of the grains on the lid (N)"}
