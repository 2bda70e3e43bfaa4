# Point-to-point ICP on the registration core (Besl & McKay's objective, a Gauss-Newton step).
name: P2P
description: point-to-point ICP on the core
residual: point_to_point
kernel: none
solver: gauss_newton
