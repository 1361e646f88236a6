# beacon.yaml with stage 3 (the paper's Sec. III: "If the control objectives of the bang-bang
# control are considered to be a new goal, the next (the highest) resolution level is formed where
# the system learns how to provide the oscillation free motion"): once an attitude level's control is
# bang-bang, a new level with the goal "make f = c and df = 0" (both bands the met fifth of that
# level's) acts within that fifth where that level has no rule, starting from the recent steps judged
# by its goal; where neither level knows a rule there, the random signal comes as doublets
# (controller/damping.py, controller/doublets.py, docs/learner.md).  Off by default: on seeds 1-20
# (2026-12-25) the level forms on 18; over the 20 episodes after it against the 20 before, the
# overshoot falls 1.8x and the chatter 2.0x (1.9x and 1.6x on the acceptance seeds 101-120), and the
# flights are as fast as without it (docs/experiments.md).  Compare with
# beacon.yaml: scenarios/sweeps/stage3_seeds.yaml.
#
# The paper's protocol ("LEARNING CURVES"): all knowledge deleted except the
# bootstrap; the robot at a random pose, the beacon at a random position; when
# the robot reaches the beacon, a new random start and beacon; the knowledge
# base persists across episodes.  Sensor noise on, as in the paper.
#
# The learner sees the sensor vector (distance, then the angles of the beacon
# direction in the body's x-y and x-z planes -- though it is not told so) and
# the goal percept (the measured distance, to be brought to 0); it drives the
# four thrust channels [main, roll, pitch, yaw] with commands in [-1, 1].
# Its learner block gives the sizes, the action bounds and the target, and one key of its own:
# the defaults (learner v2) are the settings under which this scenario learned -- both angles as
# sub-goals pursued at once, each level on the channel its random trials showed to
# matter, the rest at mid-range, and rules whose Bayes estimate of success is low
# killed (docs/learner.md, docs/notebook.md).
# beacon.yaml measured 2026-12-24 with scenarios/sweeps/beacon_seeds.yaml (last fifth of the
# episodes, mean distance_per_step against a random policy on the same seed), seeds 1-20:
# median 3.7x (2.9-5.4x), beacon reached in a median 98 % (84-100 %); stage 3 was measured
# before that day's aim (c the good schemata's mean).  See README.md and docs/experiments.md.
name: beacon_stage3
description: beacon.yaml with stage 3's levels (a bang-bang level's objective as a new goal)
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
      # The aim: the plan's c (where the nose is held) is the mean over the top 5 % of the baby
      # schemata, and a c 0.1 rad off the beacon makes the robot spiral or fly past it (seeds 4-6);
      # twice the defaults' 3000 schemata, with two angles to aim: reached more often on 14 of seeds
      # 1-20 (less on 3), distance per step better on 15 (docs/notebook.md).
      generalization: {min_schemata: 6000}
      damping: {form: true}     # stage 3: measured here before it becomes a default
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
