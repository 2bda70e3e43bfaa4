# Symmetric point-to-plane with Tukey's biweight, matched by projection into the frontal depth
# frame after three iterations on a k-d tree (which bring in laterals the coarse stage left
# beyond the window). Chosen on thesis7 S1-S3 (README, "What tuning may look at").
name: SYM_PROJ
description: symmetric point-to-plane ICP with Tukey's biweight and projective association after a 3-iteration k-d tree start, on the core
residual: symmetric
kernel: tukey
solver: gauss_newton
association: projective
params: {kernel_scale_mm: 0, kd_tree_iterations: 3}
