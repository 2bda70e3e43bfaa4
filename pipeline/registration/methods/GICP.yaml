# Generalized-ICP (Segal et al. 2009) on the core: plane-to-plane, each point's covariance
# flat along its surface, Levenberg-Marquardt steps. The covariance's variance along the normal
# is 0.01 (Segal's 0.001 is the core's default): chosen on thesis7 S1-S3, where 0.003-0.02 all
# did better than 0.001 (README, "What tuning may look at").
name: GICP
description: Generalized-ICP (plane-to-plane) on the core
residual: plane_to_plane
kernel: none
solver: levenberg_marquardt
params: {covariance_epsilon: 0.01}
