# The paper's three learning-curve cases (in the plane: scenarios/paper_plane_case1-3.yaml) over seeds 1-10,
# with the random policy on the same seeds.  The three cases differ only in the learner's
# generalization.random_moves and pruning.bayes, so they share one random baseline.
#
#   astrobaby sweep scenarios/sweeps/paper_plane_cases.yaml -o runs/sweeps/paper_plane_cases
#
# 40 runs of 30 000 steps: about 10 min on 2 cores.
name: paper_plane_cases
cases:
  case1: {scenario: ../paper_plane_case1.yaml}
  case2: {scenario: ../paper_plane_case2.yaml}
  case3: {scenario: ../paper_plane_case3.yaml}
seeds: {from: 1, to: 10}
baselines: [random]
