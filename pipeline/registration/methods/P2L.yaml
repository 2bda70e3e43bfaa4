# Point-to-plane ICP on the registration core: least squares along the target's normals.
name: P2L
description: point-to-plane ICP (Chen & Medioni) on the core, Gauss-Newton
residual: point_to_plane
kernel: none
solver: gauss_newton
