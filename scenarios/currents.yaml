# A dynamic world: beacon_planar.yaml's robot and learner in a current, a world-frame
# force F(x, t) = F0 + A sin(2 pi t / T + k . x) with F0 = 0.3 N along +x and A = 0.4 N
# along y, T = 30 s, k = 0.3 rad/m along x -- up to a sixth of the 4 N main engine,
# varying in time and space.  The learner is not told of the current.
#
# What it tests: whether the learned attitude and approach schemata hold against a
# disturbance they cannot sense directly (only through its effect on the distance and
# the bearing).  How to read it: DIR/figures/learning_curve.png and
# steps_vs_optimal.png against runs/beacon_planar's (t_optimal ignores the current);
# episodes.csv's reached column for the success rate.
# Measured 2026-12-13 (seed 1): reached in 56 % of the last two thirds of the episodes.
name: currents
description: beacon_planar with a steady and an oscillating current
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
      currents: {force: [0.3, 0.0, 0.0], amplitude: [0.0, 0.4, 0.0], period: 30.0, wavenumber: [0.3, 0.0, 0.0]}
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
