# Thesis table 5.3, S1: the previous framework. Manual poses and manual segmentation, no filters.
name: S1
description: manual poses and segmentation, no filters (the previous framework)
poses: manual
segmentation: manual
wpc: {bilateral: false, closing: false, grabcut: false, outlier_removal: false}
rpc: {bilateral: false, closing: false, grabcut: false, outlier_removal: false}
