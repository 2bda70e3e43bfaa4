# Generalized-ICP (Segal et al. 2009) on the core: plane-to-plane, each point's covariance
# flat along its surface, Levenberg-Marquardt steps. The covariance's variance along the normal
# is 0.01 (Segal's 0.001 is the core's default): chosen on thesis7 S1-S3, where 0.003-0.02 all
# did better than 0.001 (README, "What tuning may look at").
name: GICP
description: Generalized-ICP (plane-to-plane) on the core
residual: plane_to_plane
kernel: none
solver: levenberg_marquardt
# The cost stop counts only iterations whose pairs held still (at most 5 % changed), and a
# step turns at most 10 deg: from starts 10-45 deg off, the first ended runs far from the
# solution and the second overshot until no pair was left (docs/basins.md, "Fixes it showed").
params: {cost_max_pairs_changed: 0.05, max_correspondence_start_mm: 40, correspondence_decay: 0.8, max_step_rotation_deg: 10, covariance_epsilon: 0.01}
