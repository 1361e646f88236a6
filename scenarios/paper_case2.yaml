# The paper's "LEARNING CURVES", case 2: 1000 random moves before generalization
# starts -- the correlation engine first gets a broad sample of baby schemata.
# Robot and learner as in paper_case1.yaml (beacon_planar.yaml's, min_schemata
# 100); only random_moves differs from paper_case1.yaml.
#
# What it tests: whether a broad initial sample makes learning steadier.
# How to read it: DIR/figures/learning_curve.png (distance_per_step per episode and
# its moving average, like Fig. 11a), schemata.png, steps_vs_optimal.png.  The
# paper: steadier than case 1.
# Measured 2026-12-13 (seeds 1-3): reached in 93, 84, 63 % of the last two thirds of the episodes.
name: paper_case2
description: the paper's learning-curve case 2 in the plane (random_moves 1000, bayes_pruning false)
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
      min_schemata: 100     # generalize once 100 baby schemata exist (beacon_planar: 600)
      random_moves: 1000    # random moves before generalization starts
      bayes_pruning: false  # kill schemata with a low Bayes estimate of success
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
