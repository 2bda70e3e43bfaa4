# Symmetric point-to-plane on the core: the residual along the sum of both points' normals
# (Rusinkiewicz 2019's objective, linearised with the rotation applied to the source only).
name: SYM_CORE
description: symmetric point-to-plane ICP on the core
residual: symmetric
kernel: none
solver: gauss_newton
