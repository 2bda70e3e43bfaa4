#!/usr/bin/python3
"""Open3D 0.16's ICP variants on the pairs of `torsobench export-pairs`, one repeat.

Writes the CSV columns of `torsobench bench-pairs` (iterations and the kNN bound are empty:
Open3D does not report its iteration count). Each run's time includes what the method needs
beyond the clouds: the target's normals for point-to-plane, both clouds' covariances for GICP,
as the core's time includes its own. The correspondence distance, the iteration cap and the
source subsampling are the core's (20 mm, 100 iterations, every STRIDE-th source point), and
Open3D's stop criteria stay at their defaults (relative fitness and RMSE change 1e-6).
Run through scripts/bench-peers.sh, with OMP_NUM_THREADS set.
"""
import argparse
import csv
import os
import sys
import time

import numpy as np
import open3d as o3d

reg = o3d.pipelines.registration


def rotation_deg(R):
    c = (np.trace(R) - 1.0) / 2.0
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


def errors(T, T_true, centre):
    R = T[:3, :3] @ T_true[:3, :3].T
    d = (T[:3, :3] @ centre + T[:3, 3]) - (T_true[:3, :3] @ centre + T_true[:3, 3])
    return rotation_deg(R), float(np.linalg.norm(d))


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--pairs", required=True, help="folder written by torsobench export-pairs")
    ap.add_argument("--out", required=True, help="CSV file to write")
    ap.add_argument("--repeat", type=int, default=0, help="the repeat's index (a CSV column)")
    ap.add_argument("--max-correspondence-mm", type=float, default=20.0)
    ap.add_argument("--max-iterations", type=int, default=100)
    ap.add_argument("--normal-k", type=int, default=20)
    ap.add_argument(
        "--method",
        action="append",
        help="NAME=KIND:STRIDE with KIND p2p, p2l or gicp (repeatable; default "
        "O3D_P2P=p2p:6 O3D_P2L=p2l:6 O3D_P2L_S8=p2l:8 O3D_GICP=gicp:6)",
    )
    a = ap.parse_args()
    specs = a.method or ["O3D_P2P=p2p:6", "O3D_P2L=p2l:6", "O3D_P2L_S8=p2l:8", "O3D_GICP=gicp:6"]
    methods = []
    for s in specs:
        name, rest = s.split("=", 1)
        kind, stride = rest.split(":")
        if kind not in ("p2p", "p2l", "gicp"):
            sys.exit(f"bench_open3d: --method {s}: KIND must be p2p, p2l or gicp")
        methods.append((name, kind, int(stride)))
    dirs = sorted(
        d for d in os.listdir(a.pairs) if os.path.isfile(os.path.join(a.pairs, d, "pair.yaml"))
    )
    if not dirs:
        sys.exit(f"bench_open3d: {a.pairs}: no pair folders (made by torsobench export-pairs)")
    criteria = reg.ICPConvergenceCriteria(max_iteration=a.max_iterations)
    knn = o3d.geometry.KDTreeSearchParamKNN(knn=a.normal_k)
    header = ["pair", "method", "repeat", "time_ms", "iterations", "reason", "cap_hit", "status",
              "rotation_error_deg", "translation_error_mm", "source_used", "target_points",
              "knn_build_ms", "knn_query_ms", "knn_bound_ms"]
    rows = []
    for d in dirs:
        base = os.path.join(a.pairs, d)
        source = o3d.io.read_point_cloud(os.path.join(base, "source.ply"))
        target_file = os.path.join(base, "target.ply")
        T_init = np.loadtxt(os.path.join(base, "T_init.txt"))
        true_file = os.path.join(base, "T_true.txt")
        T_true = np.loadtxt(true_file) if os.path.exists(true_file) else None
        centre = np.asarray(source.points).mean(axis=0)
        n = len(source.points)
        for j in range(len(methods)):
            name, kind, stride = methods[(j + a.repeat) % len(methods)]
            src = source.select_by_index(list(range(0, n, stride)))
            tgt = o3d.io.read_point_cloud(target_file)  # fresh: no normals from an earlier run
            t0 = time.perf_counter()
            if kind == "p2p":
                r = reg.registration_icp(src, tgt, a.max_correspondence_mm, T_init,
                                         reg.TransformationEstimationPointToPoint(), criteria)
            elif kind == "p2l":
                tgt.estimate_normals(knn)
                tgt.orient_normals_towards_camera_location(np.zeros(3))
                r = reg.registration_icp(src, tgt, a.max_correspondence_mm, T_init,
                                         reg.TransformationEstimationPointToPlane(), criteria)
            else:
                src.estimate_covariances(knn)
                tgt.estimate_covariances(knn)
                r = reg.registration_generalized_icp(
                    src, tgt, a.max_correspondence_mm, T_init,
                    reg.TransformationEstimationForGeneralizedICP(), criteria)
            ms = (time.perf_counter() - t0) * 1000.0
            rot = trans = ""
            if T_true is not None:
                e = errors(np.asarray(r.transformation), T_true, centre)
                rot, trans = f"{e[0]:.6g}", f"{e[1]:.6g}"
            rows.append([d, name, a.repeat, f"{ms:.6g}", "", "", "", "ok", rot, trans,
                         len(src.points), len(tgt.points), "", "", ""])
    with open(a.out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)
    print(f"wrote {a.out}: {len(dirs)} pairs x {len(methods)} methods")


if __name__ == "__main__":
    main()
