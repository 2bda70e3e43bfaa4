# Point-to-plane with Tukey's biweight, matched by projection into the frontal depth frame (the
# nearest frontal point within 5 x 5 pixels of where a lateral point lands) after three
# iterations on a k-d tree. Each sampled lateral point moves onto the plane fitted through its
# 5 x 5 pixel window, and its residual is measured to the plane fitted through the frontal
# point's; the farthest 10 % of the pairs are dropped; every 12th lateral point takes part.
# Chosen on thesis7 S1-S3 (README, "What tuning may look at").
name: P2L_PROJ_TUKEY
description: point-to-plane ICP with Tukey's biweight and projective association after a 3-iteration k-d tree start, both views' fitted planes, on the core
residual: point_to_plane
kernel: tukey
solver: gauss_newton
association: projective
# The cost stop counts only iterations whose pairs held still (at most 5 % changed), and a
# step turns at most 10 deg: from starts 10-45 deg off, the first ended runs far from the
# solution and the second overshot until no pair was left (docs/basins.md, "Fixes it showed").
params: {cost_max_pairs_changed: 0.05, max_correspondence_start_mm: 40, correspondence_decay: 0.8, max_step_rotation_deg: 10, kernel_scale_mm: 0, kd_tree_iterations: 3, grid_normal_radius_px: 2, source_stride: 12, trim_fraction: 0.9, plane_at_centroid: 1}
