# A dynamic world: beacon_planar.yaml's robot and learner among four spherical
# obstacles (radius 1.5 m, on the x and y axes 6 m from the start area, so that many
# straight paths to the beacon cross one), with the obstacle sensor groups on: the
# learner's percept grows from 3 to 6 channels -- distance and bearing to the beacon,
# then surface range (at most 8 m) and bearing (yaw, pitch) of the nearest obstacle.  Obstacles do not stop the robot;
# each entry is counted (robot.collisions, logged per episode in episodes.csv).
# The learner's goal is still only the distance: nothing tells it collisions are bad.
#
# What it tests: whether the learner still finds the beacon-bearing feature among
# twice as many channels, and how often it flies through obstacles on the way.
# How to read it: DIR/figures/learning_curve.png against runs/beacon_planar's;
# episodes.csv's collisions column (entries per episode); `astrobaby kb show` for
# the feature found (a beacon-bearing channel is x1, the obstacle channels x3-x5).
# Measured 2026-12-13 (seed 1): reached in 43 % of the last two thirds of the episodes; 25
# obstacle entries in 90 episodes.
name: obstacles
description: beacon_planar with four spherical obstacles and the obstacle sensors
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
      obstacles:
        - {center: [6.0, 0.0, 0.0], radius: 1.5}
        - {center: [-6.0, 0.0, 0.0], radius: 1.5}
        - {center: [0.0, 6.0, 0.0], radius: 1.5}
        - {center: [0.0, -6.0, 0.0], radius: 1.5}
      sensors:
        distance: {noise: 0.0005}
        angles: {noise: 0.0005}
        off_axis: false
        obstacle_range: {noise: 0.0005}
        obstacle_bearing: {noise: 0.0005}
        obstacle_max_range: 8.0
  learner:
    type: schema-learner
    parameters:
      percept_size: 6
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
    collisions: robot.collisions
