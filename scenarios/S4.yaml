# Thesis table 5.3, S4: as S3, plus outlier removal on rPC.
name: S4
description: as S3, plus outlier removal on rPC
poses: automatic
segmentation: automatic
wpc: {bilateral: true, closing: true, grabcut: true, outlier_removal: true}
rpc: {bilateral: true, closing: true, grabcut: true, outlier_removal: true}
