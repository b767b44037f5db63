#!/usr/bin/env python3
"""Segmentation benchmark: chairlift-perception against Open3D on the same clouds.

Runs the same stages (merge, voxel grid, statistical outlier removal, RANSAC
ground plane, Euclidean clustering = DBSCAN with min_points 1, keep the largest,
normals by PCA over k neighbours oriented toward a camera) with Open3D on the
clouds of a scene rendered by `chairlift-sim render`, and `chairlift-perception
bench` on the same files, and prints both timings (median of --repeat runs) and
both point counts side by side.

    scripts/bench-perception.py --scene out/scene          # renders dining:3 first if missing
    scripts/bench-perception.py --scene D --repeat 5 --json

The venv: python3 -m venv .venv-bench && .venv-bench/bin/pip install -r scripts/requirements-bench.txt
(this script creates it if it is missing and it was not started from inside it).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VENV = os.path.join(ROOT, ".venv-bench")


def ensure_venv():
    """Re-run this script inside .venv-bench (creating it) when open3d is missing."""
    try:
        import open3d  # noqa: F401
        return
    except ImportError:
        pass
    py = os.path.join(VENV, "bin", "python")
    if os.path.abspath(sys.prefix) == os.path.abspath(VENV):
        sys.exit("bench-perception: open3d does not import inside .venv-bench (is Debian's libusb-1.0-0 installed?)")
    if not os.path.exists(py):
        print("bench-perception: creating .venv-bench", file=sys.stderr)
        subprocess.check_call([sys.executable, "-m", "venv", VENV])
    subprocess.check_call([py, "-m", "pip", "install", "-q", "-r", os.path.join(ROOT, "scripts", "requirements-bench.txt")])
    os.execv(py, [py] + sys.argv)


def binary(name):
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
    path = os.path.join(target, "release", name)
    if not os.path.exists(path):
        sys.exit(f"bench-perception: {path} missing; build with cargo build --release")
    return path


def open3d_segment(o3d, np, clouds, cameras, p):
    """One run of the pipeline in Open3D; returns (counts, ms per stage)."""
    ms, counts = {}, {}
    t_all = time.perf_counter()
    t = time.perf_counter()
    merged = o3d.geometry.PointCloud()
    for c in clouds:
        merged += c
    counts["merged"] = len(merged.points)
    ms["merge"] = (time.perf_counter() - t) * 1e3

    t = time.perf_counter()
    vox = merged.voxel_down_sample(p["voxel_size"])
    counts["voxel"] = len(vox.points)
    ms["voxel"] = (time.perf_counter() - t) * 1e3

    def outliers(cloud):
        t = time.perf_counter()
        kept, _ = cloud.remove_statistical_outlier(nb_neighbors=p["sor_neighbours"], std_ratio=p["sor_std_ratio"])
        counts["outliers"] = len(kept.points)
        ms["outliers"] = (time.perf_counter() - t) * 1e3
        return kept

    inl = vox if p["sor_after_ground"] else outliers(vox)
    t = time.perf_counter()
    model, idx = inl.segment_plane(distance_threshold=p["plane_threshold"], ransac_n=3,
                                   num_iterations=p["plane_iterations"], probability=p["plane_confidence"])
    off = inl.select_by_index(idx, invert=True)
    a, b, c, d = model
    if c < 0:
        a, b, c, d = -a, -b, -c, -d
    pts = np.asarray(off.points)
    above = off.select_by_index(np.nonzero(pts @ np.array([a, b, c]) + d > 0)[0])
    counts["ground"] = len(above.points)
    ms["ground"] = (time.perf_counter() - t) * 1e3
    if p["sor_after_ground"]:
        above = outliers(above)

    t = time.perf_counter()
    labels = np.asarray(above.cluster_dbscan(eps=p["cluster_tolerance"], min_points=1))
    sizes = np.bincount(labels[labels >= 0]) if labels.size else np.array([], dtype=int)
    if sizes.size == 0 or sizes.max() < p["cluster_min_points"]:
        raise RuntimeError("open3d: no cluster large enough")
    obj = above.select_by_index(np.nonzero(labels == int(sizes.argmax()))[0])
    counts["cluster"] = len(obj.points)
    counts["clusters"] = int((sizes >= p["cluster_min_points"]).sum())
    ms["cluster"] = (time.perf_counter() - t) * 1e3

    t = time.perf_counter()
    obj.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(knn=p["normal_neighbours"]))
    # Open3D orients toward one location; chairlift toward the camera that saw each
    # point. Per point toward the nearer camera here (numpy), close to the same work.
    pts = np.asarray(obj.points)
    n = np.asarray(obj.normals)
    eyes = np.array(cameras)
    d2 = ((pts[:, None, :] - eyes[None, :, :]) ** 2).sum(-1)
    to_eye = eyes[d2.argmin(1)] - pts
    flip = (n * to_eye).sum(1) < 0
    n[flip] *= -1
    obj.normals = o3d.utility.Vector3dVector(n)
    ms["normals"] = (time.perf_counter() - t) * 1e3
    ms["total"] = (time.perf_counter() - t_all) * 1e3
    return counts, ms, obj


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=os.path.join(ROOT, "out", "bench-scene"),
                    help="folder with cam0.ply cam1.ply cameras.json (rendered if missing)")
    ap.add_argument("--chair", default="dining:3", help="chair to render when the scene is missing")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--paper-order", action="store_true",
                    help="outlier removal before the ground (the paper's order) instead of after it")
    ap.add_argument("--json", action="store_true", help="machine-readable result on stdout")
    args = ap.parse_args()
    if args.repeat < 1:
        sys.exit("bench-perception: --repeat must be at least 1")
    ensure_venv()
    import numpy as np
    import open3d as o3d

    scene = args.scene
    clouds = [os.path.join(scene, "cam0.ply"), os.path.join(scene, "cam1.ply")]
    render = None
    if not all(os.path.exists(c) for c in clouds):
        t = time.perf_counter()
        out = subprocess.run([binary("chairlift-sim"), "render", "--chair", args.chair, "--out-dir", scene,
                              "--seed", str(args.seed), "--json"], check=True, capture_output=True, text=True)
        render = json.loads(out.stdout)
        render["wall_ms"] = (time.perf_counter() - t) * 1e3
    with open(os.path.join(scene, "cameras.json")) as f:
        cameras = [c["position"] for c in json.load(f)["cameras"]]

    extra = ["--sor-after-ground", "false"] if args.paper_order else []
    out = subprocess.run([binary("chairlift-perception"), "bench", *clouds, "--repeat", str(args.repeat), "--json", *extra],
                         check=True, capture_output=True, text=True)
    ours = json.loads(out.stdout)

    p = ours["params"]  # the very parameters (and stage order) chairlift used
    pcds = [o3d.io.read_point_cloud(c) for c in clouds]
    o3d.utility.random.seed(args.seed)
    runs = [open3d_segment(o3d, np, pcds, cameras, p) for _ in range(args.repeat)]
    o3d_counts = runs[0][0]
    o3d_ms = {k: statistics.median(r[1][k] for r in runs) for k in runs[0][1]}

    stages = list(ours["stage_order"]) + ["total"]
    counts = {"merge": "merged", "voxel": "voxel", "outliers": "outliers", "ground": "ground", "cluster": "cluster"}
    result = {
        "scene": scene, "repeat": args.repeat, "open3d_version": o3d.__version__,
        "chairlift": {"ms": ours["ms"], "points": ours["points"], "threads": ours["threads"]},
        "open3d": {"ms": o3d_ms, "points": {k: o3d_counts[k] for k in counts.values()}},
        "speedup_total": o3d_ms["total"] / ours["ms"]["total"],
    }
    if render:
        result["render"] = render
    if args.json:
        print(json.dumps(result))
        return
    print(f"stage order: {' -> '.join(ours['stage_order'])}")
    print(f"scene {scene}, median of {args.repeat} runs, chairlift on {ours['threads']} threads, Open3D {o3d.__version__}")
    if render:
        print(f"render (both cameras): {render['ms']['render']:.1f} ms")
    print(f"{'stage':<10} {'chairlift ms':>13} {'open3d ms':>10}   {'count':<9} {'chairlift':>9} {'open3d':>9}")
    for s in stages:
        c = counts.get(s, "")
        cc = f"{ours['points'][c]:>9} {o3d_counts[c]:>9}" if c else ""
        print(f"{s:<10} {ours['ms'][s]:>13.1f} {o3d_ms[s]:>10.1f}   {c:<9} {cc}")
    print(f"speed-up (Open3D total / chairlift total): {result['speedup_total']:.2f}")


if __name__ == "__main__":
    main()
