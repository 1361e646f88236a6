# Open loop: a constant force along the nose (+x) from the main engine.
# 2 N on 10 kg: x = 1/2 (F / m) t^2 = 2.5 m at t = 5 s (robot.position[0]).
name: open_loop_translate
description: constant body-fixed force through the centre of mass
seed: 1
step: 0.01            # s
stop: {time: 5.0}     # s
components:
  robot:
    type: exudyn-robot
    parameters:
      mass: 10.0          # kg
      layout: sub
      max_force: 2.0      # N, main engine
      beacon: {position: [20.0, 0.0, 0.0]}
  engine:
    type: schedule
    parameters:
      time: [0.0]
      signals:
        u: [[1.0, 0.0, 0.0, 0.0]]     # main engine full on
connections:
  - robot.thrust <- engine.u
record:
  - robot.position
  - robot.velocity
  - robot.force
  - robot.distance
