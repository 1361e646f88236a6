# beacon_planar.yaml over the development seeds 1-20, with the random policy on the same seeds:
# the planar counterpart of beacon_seeds.yaml (the acceptance seeds 101-120 are in v2_acceptance.yaml).
#
#   astrobaby sweep scenarios/sweeps/planar_seeds.yaml -o runs/sweeps/planar_seeds
#
# 40 runs (30 000 steps): about 4 min on 2 cores.
name: planar_seeds
scenario: ../beacon_planar.yaml
seeds: {from: 1, to: 20}
baselines: [random]
