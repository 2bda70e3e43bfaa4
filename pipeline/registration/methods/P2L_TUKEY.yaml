# Point-to-plane with Tukey's biweight: residuals beyond 4.685 x 1.4826 MAD weigh nothing.
name: P2L_TUKEY
description: point-to-plane ICP with Tukey's biweight (scale from the MAD) on the core
residual: point_to_plane
kernel: tukey
solver: gauss_newton
params: {kernel_scale_mm: 0}
