# A dynamic world: beacon_planar.yaml (the planar robot and learner, see
# docs/learner.md) with a moving beacon -- each episode it starts at a random point and
# drifts at a constant 0.11 m/s (0.1 m/s along +x, 0.05 m/s along -y; the main engine
# accelerates the robot by 0.4 m/s^2).  The learner is not told; its goal is still the
# measured distance.
#
# What it tests: whether schemata learned while the target moves still null the
# bearing and close the distance (the beacon's velocity changes the angle rates the
# schemata see).  How to read it: DIR/figures/learning_curve.png against
# runs/beacon_planar's (start distance / steps, higher is better; a moving beacon
# makes episodes longer or shorter depending on its direction), steps_vs_optimal.png
# (t_optimal is computed for the beacon where it is at the episode start, so it is a
# rough yardstick here), signals.csv's robot.beacon columns for the beacon's path.
# Measured 2026-12-13 (seed 1): reached in 58 % of the last two thirds of the episodes.
name: moving_beacon
description: beacon_planar with a beacon drifting at 0.1 m/s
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
      beacon: {velocity: [0.1, -0.05, 0.0]}   # m/s, from beacon_position at each episode start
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
record: [robot.distance, robot.angles, robot.thrust, learner.acting_level, learner.command_levels, learner.n_schemata, robot.beacon]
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
