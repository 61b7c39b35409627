# Heat conduction (force-laws.md 6.6): two and a half thousand beads at 20 C (293.15 K)
# poured into a box whose floor is held at 100 C (373.15 K); the bed settles
# in the first 0.3 s, warming from below through its contacts from the first
# touch of the floor on.
# Headline quantity: mean_temperature.png (mean, min and max particle
# temperature over time) and floor_heat_flow.png (heat into the floor, W;
# negative while the floor heats the bed).
#
# Time scale, honestly: the beads are "thermally fast". Their specific heat
# (1 J/(kg K)) is 840 times below glass's and their conductivity (50 W/(m K))
# 50 times above it, and the DEM-softened E = 1e7 Pa (glass: 6e10) enlarges
# the contact radii (6000)^(1/3) = 18 times. Conduction time scales as
# m c_p / h_c (6.6.1), so the 1.2 s simulated here stand for
# 840 x 50 x 18 x 1.2 s = about ten days of contact conduction in a real bed
# of glass beads (where the gas in the gaps, which this model leaves out,
# would in fact carry most of the heat). Only the shape of the curves
# carries over.
# (dt sum(h)/(m c_p) stays below 0.04, far below the explicit update's limit,
# see summary.json heat.thermal_step_ratio_max.)
grist: 1
name: heated bed
seed: 7
gravity: [0, 0, -9.81]
domain: {min: [-0.05, -0.05, -0.02], max: [0.05, 0.05, 0.15]}
time:
  duration: 1.2
  # 1/12 of the shortest contact time (beads on the steel floor at the
  # 1.8 m/s of a fall over the domain height); `auto` would take 1/40 and
  # four times as many steps.
  dt: 3.0e-5
heat:
  model: chaudhuri            # or rocky_linear: the same numbers (6.6.3)
  initial_temperature: 293.15 # K, for sources without their own temperature
  contact_radius: harmonic    # R* (section 9 point 11: the sources' "geometric mean" is the other choice)
materials:
  - {name: beads, density: 2500, youngs_modulus: 1.0e7, poisson_ratio: 0.25,
     thermal_conductivity: 50, specific_heat: 1.0}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.30,
     thermal_conductivity: 45, specific_heat: 470}
interactions:
  - {materials: [beads, beads], law: hertz_mindlin, restitution: 0.3, friction: 0.5, rolling_friction: 0.02}
  - {materials: [beads, steel], law: hertz_mindlin, restitution: 0.3, friction: 0.5, rolling_friction: 0.02}
walls:
  # The hot floor: a plane held at 100 C.
  - name: floor
    type: plane
    material: steel
    point: [0, 0, 0]
    normal: [0, 0, 1]
    temperature: 373.15
  # Adiabatic side walls (no temperature); the box's own bottom lies below the floor.
  - name: sides
    type: box
    material: steel
    min: [-0.04, -0.04, -0.01]
    max: [0.04, 0.04, 0.14]
particles:
  - name: beads
    material: beads
    radius: {distribution: uniform, min: 2.3e-3, max: 2.7e-3}
    temperature: 293.15
    fill:
      region: {type: box, min: [-0.037, -0.037, 0.003], max: [0.037, 0.037, 0.13]}
      count: 2500
output:
  every: 0.1
  log_every: 0.01
  plot: true
  plots:
    - {file: mean_temperature.png, y: [mean_temperature, min_temperature, max_temperature],
       y_label: "particle temperature (K)", title: "heated bed: particle temperatures"}
    - {file: floor_heat_flow.png, y: floor_heat_flow, y_label: "heat into the floor (W)",
       title: "heated bed: heat flow into the hot floor (negative: the floor heats the bed)"}
