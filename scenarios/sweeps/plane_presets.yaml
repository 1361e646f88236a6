# learner v2's defaults against the plane's earlier settings (preset plane-v1) on the planar scenarios:
# the comparison of docs/notebook.md (2026-12-15, "learner v2: one configuration"), development seeds.
#
#   astrobaby sweep scenarios/sweeps/plane_presets.yaml -o runs/sweeps/plane_presets
#   astrobaby sweep scenarios/sweeps/plane_presets.yaml --seeds 1:20     # beacon_planar's 20 seeds
#
# 48 runs of 30 000 steps: about 16 min on 2 cores (the FMU and obstacle scenarios are the slow ones).
name: plane_presets
cases:
  planar: {scenario: ../beacon_planar.yaml}
  planar-v1: {scenario: ../beacon_planar.yaml, overrides: {components.learner.parameters.preset: plane-v1}}
  thruster: {scenario: ../thruster_fmu2.yaml}
  thruster-v1: {scenario: ../thruster_fmu2.yaml, overrides: {components.learner.parameters.preset: plane-v1}}
  moving: {scenario: ../moving_beacon.yaml}
  moving-v1: {scenario: ../moving_beacon.yaml, overrides: {components.learner.parameters.preset: plane-v1}}
  obstacles: {scenario: ../obstacles.yaml}
  obstacles-v1: {scenario: ../obstacles.yaml, overrides: {components.learner.parameters.preset: plane-v1}}
  currents: {scenario: ../currents.yaml}
  currents-v1: {scenario: ../currents.yaml, overrides: {components.learner.parameters.preset: plane-v1}}
  low-visibility: {scenario: ../low_visibility.yaml}
  low-visibility-v1: {scenario: ../low_visibility.yaml, overrides: {components.learner.parameters.preset: plane-v1}}
seeds: {from: 1, to: 4}
