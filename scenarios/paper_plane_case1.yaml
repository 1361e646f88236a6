# The paper's "LEARNING CURVES", case 1: no initial random moves -- generalization
# (the correlation engine, operator G) may start from the first schemata.  The
# robot is beacon_planar.yaml's (a main engine and one couple, in the plane), and so
# is the learner, but for the plane's earlier settings (preset plane-v1) and
# min_schemata 100 instead of 3000 (3000 baby schemata take far longer to collect
# than case 2's 1000 random moves, which would make cases 1 and 2 the same run); the
# three cases differ only in generalization.random_moves and pruning.bayes.
#
# What it tests: how the learning curve rises when generalization starts early.
# How to read it: DIR/figures/learning_curve.png (distance_per_step per episode and
# its moving average; higher is better, like the paper's Fig. 10a), schemata.png
# (schemata alive and killed vs steps; no kills here), steps_vs_optimal.png
# (steps / t_optimal; 1 is time-optimal).  The paper: case 1 rises but is noisier
# than case 2.
# Measured 2026-12-13 (seeds 1-3, docs/experiments.md): beacon reached in 4, 43, 20 %
# of the last two thirds of the episodes (case 2: 93, 84, 63 %): its stage 1 found biased
# headings, and on seed 1 a spurious conjunct.
name: paper_plane_case1
description: the paper's learning-curve case 1 in the plane (generalization.random_moves 0, pruning.bayes false)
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
      generalization: {min_schemata: 100, random_moves: 0}   # the case: generalize from the start, once 100 baby schemata exist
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
