# The CI sweep: the `synth --preset ci` patients x S1-S4 x M1-M5 with the default profile, fast
# enough for every push. `torsobench check` compares its results with reports/baselines/ci.yaml.
name: ci
description: ci preset patients x S1-S4 x M1-M5, default profile
patients: all
scenarios: [S1, S2, S3, S4]
methods: [M1, M2, M3, M4, M5]
profile: default
cell_time_cap_s: 120
