# Thesis table 5.3, S3: as S2, plus the preliminary processing on the registration clouds rPC.
name: S3
description: as S2, plus preliminary processing on rPC
poses: automatic
segmentation: automatic
wpc: {bilateral: true, closing: true, grabcut: true, outlier_removal: true}
rpc: {bilateral: true, closing: true, grabcut: true, outlier_removal: false}
