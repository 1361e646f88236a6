# The paper's protocol on the 3-D robot (as scenarios/beacon.yaml: random pose, random beacon,
# noise on, 400-step episodes, but the ZY Euler angles), with earlier learner settings under which
# its attitude level learns to null the first angle it found (docs/experiments.md): over 40 000
# steps the mean |x1| (the yaw) falls from 2.0 rad in the first fifth to 0.9 rad in the last,
# against 2.5 for a random policy (seed 1, measured 2026-12-15), while the body's rates stay
# bounded.  The robot does not reach the beacon more often than a random policy: the second
# angle is not nulled.
# scenarios/beacon.yaml is the 3-D protocol under which it does.  The test of Bayes pruning with
# re-encounters and coarser baby schemata (the schema count levels off) runs on this one.
name: beacon_3d
description: the paper's protocol in 3-D, with the settings under which the attitude level learns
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
  learner:
    type: schema-learner
    parameters:
      percept_size: 3
      action_size: 4
      action: {low: -1.0, high: 1.0, levels: 5}
      target: 0.0
      preset: space-v1      # the earlier 3-D settings this scenario documents (docs/experiments.md)
connections:
  - learner.percept <- robot.sensors
  - learner.goal <- robot.sensors[0]
  - robot.thrust <- learner.action
record: [robot.angular_velocity, robot.distance, robot.angles, robot.position, robot.rotation, robot.beacon,
         robot.thrust, learner.action, learner.acting_level, learner.n_schemata, learner.n_levels]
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
