# beacon.yaml's 120 development runs (seeds 1-20, unpermuted and with channel_permutation 1-5) with the
# re-evaluation switched off (attention.progress_window: null): does the review still earn its place?
# Measured 2026-12-24 (docs/notebook.md, "the review switched off"; data in docs/figures/review_off/):
# 84 of the 100 permuted runs >= 80 % reached in the last fifth against 94 with the review, 18 of the
# 20 unpermuted against 20.  Compare run by run with beacon_permuted.yaml and beacon_seeds.yaml.  The data
# were written by two sweeps of these same runs, the permuted and the unpermuted apart (permuted/ and
# seeds/, their case names without the null permutation); a run of this file gives the same runs (checked
# on seed 1: episodes.csv byte-identical).  No random baseline: the runs are compared by their reach
# (a ratio to random takes beacon_seeds.yaml's random runs, which do not use the learner).
#
#   astrobaby sweep scenarios/sweeps/review_off.yaml -o runs/sweeps/review_off
#
# 120 runs of 40 000 steps: about 30 min on 2 cores.
name: review_off
scenario: ../beacon.yaml
grid:
  channel_permutation: [null, 1, 2, 3, 4, 5]
  components.learner.parameters.attention.progress_window: [null]
seeds: {from: 1, to: 20}
