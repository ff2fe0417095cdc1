#!/usr/bin/python3
"""The volumetric baseline of bench/run_pipeline_bench.sh: Open3D's screened Poisson reconstruction
(Kazhdan & Hoppe 2013) of the same aligned bunny scans that `meshzipper merge` zippers.

Usage: /usr/bin/python3 bench/open3d_poisson.py CONF [--first N] [--depth 9] [--out OUT.ply]

Run it with /usr/bin/python3: Debian's python3-open3d (0.16) is installed for the system Python.
The scans are read with the small ASCII PLY reader below (x y z floats; the range_grid element is
skipped) and placed with the bun.conf convention, p_world = R(d,-a,-b,-c) p + t (see
/work/shared/data/README.md). Normals are estimated per scan in the scan's own frame and turned
towards the scanner (+z there), the information the zipperer also has, then moved to the world.
Prints the seconds of each step and the size of the output on one line each.
"""
import argparse
import os
import sys
import time

import numpy as np
import open3d as o3d


def read_ascii_ply_vertices(path):
    """x, y, z of every vertex of an ASCII PLY; every other element is skipped (one line per item)."""
    with open(path, "r", encoding="ascii") as f:
        if f.readline().strip() != "ply":
            raise ValueError(f"{path}: not a PLY file")
        elements = []  # (name, count, [property names])
        for line in f:
            words = line.split()
            if not words or words[0] in ("comment", "obj_info"):
                continue
            if words[0] == "format" and words[1] != "ascii":
                raise ValueError(f"{path}: only ASCII PLY is supported, got {words[1]}")
            if words[0] == "element":
                elements.append((words[1], int(words[2]), []))
            elif words[0] == "property":
                elements[-1][2].append(words[-1])
            elif words[0] == "end_header":
                break
        points = None
        for name, count, props in elements:
            lines = [f.readline() for _ in range(count)]
            if name == "vertex":
                values = np.array(" ".join(lines).split(), dtype=np.float64).reshape(count, len(props))
                points = values[:, [props.index(c) for c in ("x", "y", "z")]]
        if points is None:
            raise ValueError(f"{path}: no vertex element")
        return points


def rotation(w, x, y, z):
    """The rotation matrix of the Hamilton quaternion w + xi + yj + zk, normalised first."""
    n = np.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def read_conf(path):
    """(file path, R, t) per bmesh line of a Stanford .conf; other keywords are skipped."""
    folder = os.path.dirname(os.path.abspath(path))
    scans = []
    with open(path, "r", encoding="ascii") as f:
        for line in f:
            words = line.split()
            if len(words) == 9 and words[0] == "bmesh":
                tx, ty, tz, a, b, c, d = map(float, words[2:])
                # The file stores the conjugate of the pose's quaternion, vector part first.
                scans.append((os.path.join(folder, words[1]), rotation(d, -a, -b, -c), np.array([tx, ty, tz])))
    return scans


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("conf", help="Stanford .conf alignment file")
    parser.add_argument("--first", type=int, default=0, help="use only the first N scans (0: all)")
    parser.add_argument("--depth", type=int, default=9, help="octree depth of the Poisson solve")
    parser.add_argument("--out", help="write the reconstructed mesh here (PLY)")
    args = parser.parse_args()

    t0 = time.perf_counter()
    scans = read_conf(args.conf)
    if args.first:
        scans = scans[: args.first]
    clouds = []
    for path, r, t in scans:
        pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(read_ascii_ply_vertices(path)))
        clouds.append((pcd, r, t))
    t1 = time.perf_counter()

    merged = o3d.geometry.PointCloud()
    for pcd, r, t in clouds:
        # 2 mm ~ 4 sample spacings: enough neighbours for a stable plane, below the bunny's features.
        pcd.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=0.002, max_nn=30))
        pcd.orient_normals_to_align_with_direction(np.array([0.0, 0.0, 1.0]))  # towards the scanner
        m = np.eye(4)
        m[:3, :3], m[:3, 3] = r, t
        pcd.transform(m)
        merged += pcd
    t2 = time.perf_counter()

    mesh, _densities = o3d.geometry.TriangleMesh.create_from_point_cloud_poisson(merged, depth=args.depth)
    t3 = time.perf_counter()
    if args.out:
        o3d.io.write_triangle_mesh(args.out, mesh)

    print(f"scans {len(scans)}  points {len(merged.points)}  depth {args.depth}")
    print(f"seconds read {t1 - t0:.2f}  normals {t2 - t1:.2f}  poisson {t3 - t2:.2f}  total {t3 - t0:.2f}")
    print(f"output vertices {len(mesh.vertices)}  triangles {len(mesh.triangles)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
