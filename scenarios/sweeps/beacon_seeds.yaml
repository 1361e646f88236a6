# beacon.yaml (3-D, the default scenario) over seeds 1-20, with the random policy on the same seeds
# (the learner's bootstrap alone: the baseline of the README's learning figure and table).
#
#   astrobaby sweep scenarios/sweeps/beacon_seeds.yaml -o runs/sweeps/beacon_seeds
#
# 40 runs of 40 000 steps: about 6 min on 2 cores.  A quick look: --seeds 1:4 --steps 4000.
name: beacon_seeds
scenario: ../beacon.yaml
seeds: {from: 1, to: 20}
baselines: [random]
