# Learner v2's acceptance against plant FMUs with the defaults, seeds 101-105: the C plant FMU
# (FMI 2.0 and 3.0) and the Exudyn plant exported through pythonfmu.  Build them first:
#   python fmus/thruster/build.py
#   astrobaby export plant scenarios/beacon_planar.yaml -o fmus/build/AstroBabyPlant.fmu
#
#   astrobaby sweep scenarios/sweeps/v2_acceptance_fmus.yaml -o runs/sweeps/v2_acceptance_fmus
#
# 15 runs of 30 000 steps: about 5 min on 2 cores.
name: v2_acceptance_fmus
cases:
  thruster-fmi2: {scenario: ../thruster_fmu2.yaml}
  thruster-fmi3: {scenario: ../thruster_fmu3.yaml}
  plant-fmu: {scenario: ../plant_fmu.yaml}
seeds: {from: 101, to: 105}
