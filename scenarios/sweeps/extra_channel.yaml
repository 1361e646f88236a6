# beacon_planar.yaml with and without a third action channel wired to nothing, on the same seeds.
#
#   astrobaby sweep scenarios/sweeps/extra_channel.yaml -o runs/sweeps/extra_channel
#
# 12 runs of 30 000 steps: about 3 min on 2 cores.
name: extra_channel
cases:
  plain: {scenario: ../beacon_planar.yaml}
  extra: {scenario: ../beacon_planar_extra.yaml}
seeds: {from: 1, to: 6}
