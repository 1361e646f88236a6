# Learner v2's acceptance on its own seeds (101-120), with the defaults: beacon.yaml (3-D) and
# beacon_planar.yaml, with the random policy on the same seeds.  These seeds are for judging, not
# for tuning: develop on seeds 1-20 (beacon_seeds.yaml).  The permuted channels and the plant FMUs
# have sweep files of their own (v2_acceptance_permuted.yaml, v2_acceptance_fmus.yaml).
#
#   astrobaby sweep scenarios/sweeps/v2_acceptance.yaml -o runs/sweeps/v2_acceptance
#
# 80 runs (40 000 and 30 000 steps): about 20 min on 2 cores.
name: v2_acceptance
cases:
  beacon: {scenario: ../beacon.yaml}
  planar: {scenario: ../beacon_planar.yaml}
seeds: {from: 101, to: 120}
baselines: [random]
