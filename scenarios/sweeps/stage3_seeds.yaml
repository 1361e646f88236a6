# Stage 3 over seeds 1-20: beacon.yaml with and without stage 3's levels (scenarios/beacon_stage3.yaml),
# with the random policy on the same seeds.
#
#   astrobaby sweep scenarios/sweeps/stage3_seeds.yaml -o runs/sweeps/stage3_seeds
#
# 60 runs of 40 000 steps: about 5 min on 2 cores (270-350 s on 2026-12-25).  The acceptance seeds: --seeds 101:120.
name: stage3_seeds
cases:
  stage2: {scenario: ../beacon.yaml}
  stage3: {scenario: ../beacon_stage3.yaml}
seeds: {from: 1, to: 20}
baselines: [random]
