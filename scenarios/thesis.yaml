# The thesis's comparison (chapter 5): every patient of the dataset x scenarios S1-S4 (table 5.3)
# x the five fine-registration methods M1-M5, in the bounded default profile (see
# `torsobench methods` for every value). On `synth --preset thesis7` that is 7 x 4 x 5 = 140 cells.
name: thesis
description: all patients x S1-S4 x M1-M5, default profile
patients: all
scenarios: [S1, S2, S3, S4]
methods: [M1, M2, M3, M4, M5]
profile: default
cell_time_cap_s: 120
