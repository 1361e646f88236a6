# The paper's "LEARNING CURVES", case 1, in 3-D: no initial random moves --
# generalization (the correlation engine) may start from the first 100 baby
# schemata.  Robot, learner and protocol are beacon.yaml's (as measured, before beacon.yaml's
# first generalization waited for 6000 baby schemata); the three 3-D cases differ from
# it only in the learner's generalization and pruning blocks (the plane's family:
# paper_plane_case1-3.yaml).
#
# What it tests: how the learning curve rises when generalization starts early.
# How to read it: DIR/figures/learning_curve.png (distance_per_step per episode,
# higher is better, like the paper's Fig. 10a), schemata.png (schemata alive and
# killed vs steps, like Fig. 10b; no kills here).  The paper: case 1 rises but is
# less stable than case 2.  Over 20 seeds: scenarios/sweeps/paper_3d_cases.yaml.
# A plan from 100 schemata is often of no use (seed 1: hold a distance of 32 m); it is
# judged 30 episodes after it was made and dropped (generalization.judge_after,
# controller/verdict.py), and the next one waits for twice as many schemata.
name: paper_3d_case1
description: the paper's learning-curve case 1 in 3-D (generalization from the first 100 baby schemata)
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
      # the case: generalize from the start (the defaults wait for 3000 schemata); a plan from so few is
      # often of no use, and is judged 30 episodes after it was made (the defaults never judge a plan)
      generalization: {min_schemata: 100, judge_after: 30}
      pruning: {bayes: false}   # no Bayes-estimator pruning (the defaults prune: case 3)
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
