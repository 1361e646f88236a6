# beacon_planar.yaml with its channels permuted and sign-flipped (channel_permutation 1-5) over
# the development seeds 1-20: 100 runs on which the planar learner's rarer failures show.
#
#   astrobaby sweep scenarios/sweeps/planar_permuted.yaml -o runs/sweeps/planar_permuted
#
# 100 runs (30 000 steps): about 12 min on 2 cores.
name: planar_permuted
scenario: ../beacon_planar.yaml
grid:
  channel_permutation: [1, 2, 3, 4, 5]
seeds: {from: 1, to: 20}
