# The paper's "LEARNING CURVES", case 2: 1000 random moves before generalization
# starts -- the correlation engine first gets a broad sample of baby schemata.
# Robot and learner as in paper_plane_case1.yaml (preset plane-v1, min_schemata
# 100); only generalization.random_moves differs from paper_plane_case1.yaml.
#
# What it tests: whether a broad initial sample makes learning steadier.
# How to read it: DIR/figures/learning_curve.png (distance_per_step per episode and
# its moving average, like Fig. 11a), schemata.png, steps_vs_optimal.png.  The
# paper: steadier than case 1.
# Measured 2026-12-13 (seeds 1-3): reached in 93, 84, 63 % of the last two thirds of the episodes.
name: paper_plane_case2
description: the paper's learning-curve case 2 in the plane (generalization.random_moves 1000, pruning.bayes false)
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
      preset: plane-v1      # the plane's settings of 2026-12-13: from 100 schemata the defaults learn
                            # less here (docs/notebook.md, 2026-12-15)
      generalization: {min_schemata: 100, random_moves: 1000}   # the case: 1000 random moves first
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
