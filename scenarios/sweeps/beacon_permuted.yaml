# beacon.yaml with its learner's channels permuted and sign-flipped (channel_permutation 1-5) on the
# development seeds 1-20: the set a change to the channel allocation (attention, re-evaluation) is
# judged on, 100 runs, so that a count of runs under 80 % reached can tell a change from a reshuffle
# of the failing seeds (docs/notebook.md, 2026-12-22 "the channel allocation").  No random baseline:
# the runs are compared by their reach.
#
#   astrobaby sweep scenarios/sweeps/beacon_permuted.yaml -o runs/sweeps/beacon_permuted
#
# 100 runs of 40 000 steps: about 16 min on 2 cores.
name: beacon_permuted
scenario: ../beacon.yaml
grid:
  channel_permutation: [1, 2, 3, 4, 5]
seeds: {from: 1, to: 20}
