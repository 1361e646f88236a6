# beacon.yaml over seeds 1-20 against the control laws of the same robot by the same protocol: the
# time-optimal bang-bang law and the LQR gain of each attitude axis, with the main engine fired along
# the nose, each ending an episode at the reach radius as the learner does (docs/sweeps.md).  What it
# gives: steps / t_optimal of the reached episodes (the sweep's steps_over_t_optimal) for the learner
# and for the two laws, side by side.
#
#   astrobaby sweep scenarios/sweeps/beacon_baselines.yaml -o runs/sweeps/beacon_baselines
#
# 60 runs of 40 000 steps (the laws' runs are quick): about 6 min on 2 cores.
name: beacon_baselines
scenario: ../beacon.yaml
seeds: {from: 1, to: 20}
baselines: [time-optimal, lqr]
