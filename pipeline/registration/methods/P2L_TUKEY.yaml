# Point-to-plane with Tukey's biweight: residuals beyond 4.685 x 1.4826 MAD weigh nothing.
# Every 8th lateral point takes part (the core's default is every 6th): chosen on thesis7 S1-S3,
# where it kept M3's accuracy at a quarter less time (README, "What tuning may look at").
name: P2L_TUKEY
description: point-to-plane ICP with Tukey's biweight (scale from the MAD) on the core
residual: point_to_plane
kernel: tukey
solver: gauss_newton
params: {kernel_scale_mm: 0, source_stride: 8}
