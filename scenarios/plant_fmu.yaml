# beacon_planar.yaml against the Exudyn plant exported as an FMI 2.0 co-simulation FMU through
# pythonfmu (`astrobaby export plant`), run through fmpy like any other tool's FMU: the same
# learner, unchanged, in the plane -- a main engine and the yaw couple, starts and beacons in the
# horizontal plane.  The FMU carries beacon_planar's robot (its sensor noise included; after each
# episode's reset the FMU's noise restarts from its seed).  Export it first:
#   astrobaby export plant scenarios/beacon_planar.yaml -o fmus/build/AstroBabyPlant.fmu
name: plant_fmu
description: learn to fly to a beacon in the plane, against the exported (pythonfmu) plant FMU
seed: 1
step: 0.2
stop: {steps: 30000}
order: [learner, plant]
components:
  plant:
    type: fmu
    parameters:
      fmu: ../fmus/build/AstroBabyPlant.fmu
      build_command: astrobaby export plant scenarios/beacon_planar.yaml -o fmus/build/AstroBabyPlant.fmu
  learner:
    type: schema-learner
    parameters:
      percept_size: 3       # distance, yaw, pitch
      action_size: 2        # main, yaw
connections:
  - learner.percept <- plant.sensors
  - learner.goal <- plant.sensors[0]
  - plant.thrust <- learner.action
record: [plant.distance, plant.angles, plant.thrust, learner.acting_level, learner.command_levels, learner.n_schemata]
record_interval: 1
episodes:
  component: plant
  notify: [learner]
  reset:
    start_position: {low: [-1, -1, 0], high: [1, 1, 0]}
    start_rotation: {low: [0, 0, -3.1], high: [0, 0, 3.1]}
    beacon_position: {low: [-12, -12, 0], high: [12, 12, 0]}
  reach:
    signal: plant.distance
    radius: 1.0
  max_steps: 400
  log:
    t_optimal: {signal: plant.t_optimal, at: start, per_step: true}
    n_schemata: learner.n_schemata
    n_killed: learner.n_killed
