# The paper's protocol in the plane: the same robot with a main engine and one
# couple about its vertical axis, beacon and starts in the horizontal plane -- the
# planar counterpart of beacon.yaml (3-D), and the robot and learner of the paper's
# cases and the dynamic worlds.  The learner's block gives its sizes only: the defaults
# (learner v2).  Measured 2026-12-15 (development seeds 1-20, last fifth of 30 000
# steps): the beacon reached in a median 100 % of the episodes (69-100 %; with the
# plane's earlier settings, preset plane-v1, a median 65 %, 0-92 %); docs/notebook.md.
name: beacon_planar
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
      action_size: 2
connections:
  - learner.percept <- robot.sensors
  - learner.goal <- robot.sensors[0]
  - robot.thrust <- learner.action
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
