# Generalized-ICP (Segal et al. 2009) on the core: plane-to-plane, each point's covariance
# flat along its surface, Levenberg-Marquardt steps.
name: GICP
description: Generalized-ICP (plane-to-plane) on the core
residual: plane_to_plane
kernel: none
solver: levenberg_marquardt
