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
      hold: 1               # a random signal is held one step
      anticipation: 6       # a passed goal is judged 6 lags ahead (damping)
      significance: 1       # a typical command must win by one standard error
      refine: 4             # the attitude level's resolution: 4x the first level's
      min_depth: 2          # answers come from the two finest of the four nested scales
      context_change: true  # the context as the change over the lag, on its own (finer) quanta
      typical_desired: 0    # a typical command: the best that improves at all (and wins by significance)
      sequence: true        # the plan as a string of sub-goals, each pursued by its own level
      focus: 0.5            # each level commands the channels that explain its goodness
      pursue_met: true      # the sub-goal's level keeps pursuing where the plan calls it met
      quiet: true           # meanwhile the other channels are held at the coarser goal's quiet command
      level_bootstrap: true # a level with no rule for a situation explores there (the bootstrap)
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
