# beacon_planar.yaml against the C plant FMU (fmus/thruster, FMI 2.0, whose scalars thrust[0] ...
# the master joins into one vector `thrust`, as it joins sensors[0..2] into `sensors`) instead of the
# Exudyn robot: the same learner, unchanged, in the plane -- a main engine
# and the yaw couple (roll and pitch stay at 0), starts and beacons in the horizontal plane.
# The FMU's sensors are noise-free (beacon_planar adds sigma 0.0005).  Build the FMU first:
#   python fmus/thruster/build.py        # -> fmus/build/AstroBabyThruster-fmi2.fmu
name: thruster_fmu2
description: learn to fly to a beacon in the plane, against the C plant FMU (FMI 2.0)
seed: 1
step: 0.2
stop: {steps: 30000}
order: [learner, plant]
components:
  plant:
    type: fmu
    parameters:
      fmu: ../fmus/build/AstroBabyThruster-fmi2.fmu
      build_command: python fmus/thruster/build.py
      start: {mass: 10.0, inertia: [1.0, 2.0, 2.0], max_force: 4.0, max_torque: 0.4, substeps: 4}
  learner:
    type: schema-learner
    parameters:
      percept_size: 3       # distance, yaw, pitch
      action_size: 2        # main, yaw
connections:
  - learner.percept <- plant.sensors
  - learner.goal <- plant.sensors[0]
  - plant.thrust[0] <- learner.action[0]
  - plant.thrust[3] <- learner.action[1]
record: [plant.distance, plant.angles, plant.thrust, learner.acting_level, learner.command_levels, learner.n_schemata]
record_interval: 5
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
