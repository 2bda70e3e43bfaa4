# Point-to-plane with Tukey's biweight: residuals beyond 4.685 x 1.4826 MAD weigh nothing.
# Every 16th lateral point takes part (the core's default is every 6th), and the normals come
# from a PCA over each point's 5 x 5 pixel window instead of its 20 nearest neighbours: chosen on
# thesis7 S1-S3 (README, "What tuning may look at").
name: P2L_TUKEY
description: point-to-plane ICP with Tukey's biweight (scale from the MAD) on the core
residual: point_to_plane
kernel: tukey
solver: gauss_newton
params: {kernel_scale_mm: 0, source_stride: 16, grid_normal_radius_px: 2}
