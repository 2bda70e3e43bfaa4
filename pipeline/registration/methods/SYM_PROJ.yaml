# Symmetric point-to-plane with Tukey's biweight, matched by projection into the frontal depth
# frame (the nearest frontal point within 3 x 3 pixels of where a lateral point lands) after
# three iterations on a k-d tree (which bring in laterals the coarse stage left beyond the
# window); the normals by PCA over each point's 5 x 5 pixel window; every 10th lateral point
# takes part. Chosen on thesis7 S1-S3 (README, "What tuning may look at").
name: SYM_PROJ
description: symmetric point-to-plane ICP with Tukey's biweight and projective association after a 3-iteration k-d tree start, grid-window normals, on the core
residual: symmetric
kernel: tukey
solver: gauss_newton
association: projective
# The cost stop counts only iterations whose pairs held still (at most 5 % changed), and a
# step turns at most 10 deg: from starts 10-45 deg off, the first ended runs far from the
# solution and the second overshot until no pair was left (docs/basins.md, "Fixes it showed").
params: {cost_max_pairs_changed: 0.05, max_step_rotation_deg: 10, kernel_scale_mm: 0, kd_tree_iterations: 3, grid_normal_radius_px: 2, source_stride: 10, projective_window_px: 1}
