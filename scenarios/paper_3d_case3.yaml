# The paper's "LEARNING CURVES", case 3, in 3-D: as case 2, plus Bayes-estimator
# pruning: a schema whose estimated success probability (s + 1)/(n + 2) falls
# below pruning.kill_threshold after min_trials uses is killed -- its commands are
# no longer typical in its situation, and it leaves later generalizations.  With
# the defaults' pruning this case ran beacon.yaml's episodes exactly, until beacon.yaml's
# first generalization waited for 6000 baby schemata (this case keeps the defaults' 3000).
#
# What it tests: whether pruning bad schemata keeps the schema count flat and the
# learning curve at least as good.
# How to read it: DIR/figures/schemata.png (alive and killed vs steps, like Fig.
# 12b: the paper's count stays flat while kills grow), learning_curve.png (like
# Fig. 12a).  The paper: case 3 ends best with a flat count.
# Over 20 seeds: scenarios/sweeps/paper_3d_cases.yaml.
name: paper_3d_case3
description: the paper's learning-curve case 3 in 3-D (1000 random moves, Bayes-estimator pruning)
seed: 1
step: 0.2                 # s, the control step
stop: {steps: 40000}
order: [learner, robot]
components:
  robot:
    type: exudyn-robot
    parameters:
      mass: 10.0                 # kg
      inertia: [1.0, 2.0, 2.0]   # kg m^2
      layout: sub
      max_force: 4.0             # N, main engine
      max_torque: 0.4            # N m per couple
      substeps: 4
      sensors:
        distance: {noise: 0.0005}  # m
        angles: {noise: 0.0005}    # rad: yaw, pitch of the beacon in body axes
        off_axis: false
        angle_convention: planes   # the pitch in the x-z plane: each angle is small only ahead
  learner:
    type: schema-learner
    parameters:
      percept_size: 3
      action_size: 4
      action: {low: -1.0, high: 1.0, levels: 5}
      target: 0.0
      generalization: {random_moves: 1000}  # as case 2
      pruning: {bayes: true}   # the case (and the default): kill schemata with a low Bayes estimate of success
connections:
  - learner.percept <- robot.sensors
  - learner.goal <- robot.sensors[0]
  - robot.thrust <- learner.action
record: [robot.distance, robot.angles, robot.position, robot.rotation, robot.beacon, robot.thrust, learner.action,
         learner.acting_level, learner.command_levels, learner.n_schemata, learner.n_levels]
record_interval: 5
episodes:
  component: robot
  notify: [learner]
  reset:
    start_position: {low: [-1, -1, -1], high: [1, 1, 1]}
    start_rotation: {low: [-3.1, -3.1, -3.1], high: [3.1, 3.1, 3.1]}
    beacon_position: {low: [-12, -12, -12], high: [12, 12, 12]}
  reach:
    signal: robot.distance
    radius: 1.0
  max_steps: 400
  log:
    t_optimal: {signal: robot.t_optimal, at: start, per_step: true}
    n_schemata: learner.n_schemata
    n_killed: learner.n_killed
