# Learner v2's acceptance with the learner's channels permuted and sign-flipped
# (channel_permutation 1-5) on beacon.yaml, seed 101, with the random policy on the same runs.
#
#   astrobaby sweep scenarios/sweeps/v2_acceptance_permuted.yaml -o runs/sweeps/v2_acceptance_permuted
#
# 10 runs of 40 000 steps: about 2 min on 2 cores.
name: v2_acceptance_permuted
scenario: ../beacon.yaml
grid:
  channel_permutation: [1, 2, 3, 4, 5]
seeds: {from: 101, to: 101}
baselines: [random]
