# Point-to-plane ICP matched by projection: each moved lateral point is projected into the
# frontal depth frame and paired with the nearest frontal point within a few pixels of where it
# lands; the frontal normals come from the depth grid. No k-d tree, no kNN query.
name: P2L_PROJ
description: point-to-plane ICP with projective association (Blais & Levine; Rusinkiewicz & Levoy's "projection" matching) on the core
residual: point_to_plane
kernel: none
solver: gauss_newton
association: projective
