# Open loop: a constant torque about the body z axis (a principal axis).
# The yaw couple of the "sub" layout gives 0.2 N m; Izz = 2.5 kg m^2, so the
# robot turns by angle = 1/2 (tau / I) t^2 = 0.16 rad at t = 2 s
# (robot.rotation[2] in signals.csv).
name: open_loop_slew
description: constant body-fixed torque about a principal axis
seed: 1
step: 0.01            # s
stop: {time: 2.0}     # s
components:
  robot:
    type: exudyn-robot
    parameters:
      mass: 10.0                 # kg
      inertia: [1.0, 2.0, 2.5]   # kg m^2, principal
      layout: sub                # thrust = [main, roll, pitch, yaw]
      max_torque: 0.2            # N m per couple
      substeps: 10
  torque:
    type: schedule
    parameters:
      interpolation: step
      time: [0.0]
      signals:
        u: [[0.0, 0.0, 0.0, 1.0]]     # full yaw couple, held
connections:
  - robot.thrust <- torque.u
record:
  - robot.rotation
  - robot.angular_velocity
  - robot.position
  - robot.torque
  - robot.sensors
