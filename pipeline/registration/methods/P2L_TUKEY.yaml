# Point-to-plane with Tukey's biweight: residuals beyond 4.685 x 1.4826 MAD weigh nothing, and
# the farthest 10 % of the pairs are dropped first. Each residual is measured to the plane fitted
# through the frontal point's 5 x 5 pixel window (its centroid), whose PCA gives the normals too.
# Every 16th lateral point takes part (the core's default is every 6th). Chosen on thesis7 S1-S3
# (README, "What tuning may look at").
name: P2L_TUKEY
description: point-to-plane ICP with Tukey's biweight (scale from the MAD) on the core
residual: point_to_plane
kernel: tukey
solver: gauss_newton
# The cost stop counts only iterations whose pairs held still (at most 5 % changed), and a
# step turns at most 10 deg: from starts 10-45 deg off, the first ended runs far from the
# solution and the second overshot until no pair was left (docs/basins.md, "Fixes it showed").
params: {cost_max_pairs_changed: 0.05, max_correspondence_start_mm: 40, correspondence_decay: 0.8, max_step_rotation_deg: 10, kernel_scale_mm: 0, source_stride: 16, grid_normal_radius_px: 2, trim_fraction: 0.9, plane_at_centroid: 1}
