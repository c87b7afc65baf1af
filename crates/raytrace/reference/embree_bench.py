"""Embree peer for the infographe-raytrace speed comparison (same mesh, same rays, same run).

Usage: python3 embree_bench.py DIR NAME...   (DIR holds mesh_<mesh>.bin and rays_<name>.bin
written by `cargo run --release -p infographe-raytrace --example raybench`). For each ray set
NAME (named <mesh>__<rays>) it builds an Embree scene (embreex 4.4, `pip install embreex`) and
traces the rays with `EmbreeScene.run` (single-threaded in embreex), closest hit and occlusion,
and prints one line: NAME closest_mrays occluded_mrays build_ms, and writes the primitive ids
to prim_<name>.bin for the hit-agreement check on the Rust side.
"""
import sys
import time

import numpy as np
from embreex import rtcore_scene as rtcs
from embreex.mesh_construction import TriangleMesh


def load_mesh(path):
    raw = np.fromfile(path, dtype=np.uint32)
    nv, nt = int(raw[0]), int(raw[1])
    v = raw[2 : 2 + 3 * nv].view(np.float32).reshape(nv, 3)
    f = raw[2 + 3 * nv : 2 + 3 * nv + 3 * nt].astype(np.int32).reshape(nt, 3)
    return v, f


def load_rays(path):
    raw = np.fromfile(path, dtype=np.uint32)
    n = int(raw[0])
    data = raw[1:].view(np.float32)
    return data[: 3 * n].reshape(n, 3).copy(), data[3 * n : 6 * n].reshape(n, 3).copy()


def best_of(k, f):
    # This thread's CPU time, not wall time: the machine is shared (raybench does the same).
    best = float("inf")
    out = None
    for _ in range(k):
        t0 = time.thread_time()
        out = f()
        best = min(best, time.thread_time() - t0)
    return best, out


def main():
    d = sys.argv[1]
    scenes = {}
    for name in sys.argv[2:]:
        mesh = name.split("__")[0]
        if mesh not in scenes:
            v, f = load_mesh(f"{d}/mesh_{mesh}.bin")
            t0 = time.perf_counter()
            scene = rtcs.EmbreeScene()
            TriangleMesh(scene, v[f])
            # Embree builds lazily on the first query: time one ray to include the build.
            scene.run(np.zeros((1, 3), np.float32), np.ones((1, 3), np.float32))
            scenes[mesh] = (scene, (time.perf_counter() - t0) * 1e3)
        scene, build_ms = scenes[mesh]
        o, dirs = load_rays(f"{d}/rays_{name}.bin")
        n = len(o)
        tc, prim = best_of(5, lambda: scene.run(o, dirs))
        to, _ = best_of(5, lambda: scene.run(o, dirs, query="OCCLUDED"))
        np.asarray(prim, dtype=np.int32).tofile(f"{d}/prim_{name}.bin")
        print(f"{name} {n / tc / 1e6:.3f} {n / to / 1e6:.3f} {build_ms:.2f}")


if __name__ == "__main__":
    main()
