# The paper's three learning-curve cases in 3-D (scenarios/paper_3d_case1-3.yaml: beacon.yaml's robot,
# learner and protocol) over seeds 1-20, with the random policy on the same seeds.  The cases differ
# only in the learner's generalization and pruning blocks, so they share one random baseline.
#
#   astrobaby sweep scenarios/sweeps/paper_3d_cases.yaml -o runs/sweeps/paper_3d_cases
#
# 80 runs of 40 000 steps: about 30 min on 2 cores.  The acceptance seeds: --seeds 101:120.
name: paper_3d_cases
cases:
  case1: {scenario: ../paper_3d_case1.yaml}
  case2: {scenario: ../paper_3d_case2.yaml}
  case3: {scenario: ../paper_3d_case3.yaml}
seeds: {from: 1, to: 20}
baselines: [random]
