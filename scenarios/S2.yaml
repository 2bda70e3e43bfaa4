# Thesis table 5.3, S2: automatic poses and segmentation; preliminary processing (bilateral
# filter, closing, GrabCut) and outlier removal on the whole-view clouds wPC only.
name: S2
description: automatic poses and segmentation; preliminary processing and outlier removal on wPC
poses: automatic
segmentation: automatic
wpc: {bilateral: true, closing: true, grabcut: true, outlier_removal: true}
rpc: {bilateral: false, closing: false, grabcut: false, outlier_removal: false}
