# beacon_planar.yaml with a third action channel wired to nothing (learner.action[2] drives no
# thruster): does the learner find which of its channels matter?  Learner v2's attention target: the
# same reach in at most 1.5x the steps of beacon_planar.yaml (scenarios/sweeps/extra_channel.yaml).
# Measured 2026-12-15 (seeds 1-6, docs/notebook.md): steps until 20 episodes in a row reach at half,
# median 5 000 (4 489-15 857) against 5 751 (3 927-9 264) without the channel.
name: beacon_planar_extra
description: learn to fly to a beacon in the plane (main engine + one couple)
seed: 1
step: 0.2
stop: {steps: 30000}
order: [learner, robot]
components:
  robot:
    type: exudyn-robot
    parameters:
      mass: 10.0
      inertia: [1.0, 2.0, 2.0]
      layout: custom
      channels:
        - {name: main, range: [0, 1], nozzles: [{position: [-0.5, 0, 0], direction: [1, 0, 0], max: 4.0}]}
        - name: yaw
          range: [-1, 1]
          nozzles:
            - {position: [0.5, 0, 0], direction: [0, 1, 0], max: 0.4}
            - {position: [-0.5, 0, 0], direction: [0, -1, 0], max: 0.4}
      substeps: 4
      sensors:
        distance: {noise: 0.0005}
        angles: {noise: 0.0005}
        off_axis: false
  learner:
    type: schema-learner
    parameters:
      percept_size: 3
      action_size: 3
connections:
  - learner.percept <- robot.sensors
  - learner.goal <- robot.sensors[0]
  - robot.thrust[0] <- learner.action[0]
  - robot.thrust[1] <- learner.action[1]
record: [robot.distance, robot.angles, robot.thrust, learner.acting_level, learner.command_levels, learner.n_schemata]
record_interval: 1          # every step: analyze pairs each command with the state it answered
episodes:
  component: robot
  notify: [learner]
  reset:
    start_position: {low: [-1, -1, 0], high: [1, 1, 0]}
    start_rotation: {low: [0, 0, -3.1], high: [0, 0, 3.1]}
    beacon_position: {low: [-12, -12, 0], high: [12, 12, 0]}
  reach:
    signal: robot.distance
    radius: 1.0
  max_steps: 400
  log:
    t_optimal: {signal: robot.t_optimal, at: start, per_step: true}
    n_schemata: learner.n_schemata
    n_killed: learner.n_killed
