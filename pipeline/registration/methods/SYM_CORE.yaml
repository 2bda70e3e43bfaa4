# Symmetric point-to-plane on the core: the residual along the sum of both points' normals
# (Rusinkiewicz 2019's objective, linearised with the rotation applied to the source only).
name: SYM_CORE
description: symmetric point-to-plane ICP on the core
residual: symmetric
kernel: none
solver: gauss_newton
# The cost stop counts only iterations whose pairs held still (at most 5 % changed), and a
# step turns at most 10 deg: from starts 10-45 deg off, the first ended runs far from the
# solution and the second overshot until no pair was left (docs/basins.md, "Fixes it showed").
params: {cost_max_pairs_changed: 0.05, max_step_rotation_deg: 10}
