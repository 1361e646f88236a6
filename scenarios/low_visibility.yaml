# A dynamic world: beacon_planar.yaml's robot and learner with poor sensors --
# Gaussian noise of 0.05 m on the distance and 0.05 rad (3 degrees) on the bearing,
# 100 times beacon_planar's, and each reading dropped with probability 0.2 (a dropped
# reading holds its last value).  The goal percept is the measured, noisy distance.
#
# What it tests: whether goodness judged from noisy, stale readings still lets the
# learner find and use the bearing feature.  How to read it:
# DIR/figures/learning_curve.png and steps_vs_optimal.png against
# runs/beacon_planar's; signals.csv's robot.sensors (measured) next to
# robot.distance and robot.angles (true).
# Measured 2026-12-13 (seed 1): reached in 8 % of the last two thirds of the episodes -- near
# a random policy's 4-8 %.
name: low_visibility
description: beacon_planar with noisy sensors that drop out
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
        distance: {noise: 0.05, dropout: 0.2}
        angles: {noise: 0.05, dropout: 0.2}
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
record: [robot.distance, robot.angles, robot.thrust, learner.acting_level, learner.command_levels, learner.n_schemata, robot.sensors]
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
