"""`python -m greenflux.benchmarks.gpu_bench`: the GPU benchmark and GPU-only checks, one table.

Meant for a machine with a GPU (tools/gpu_bench_device.sh sets one up from bare): the paper's
complex scene (2000 cubes, 100 buckets, depth 10) at 1.5 × 10⁹ photons, grey and full spectrum,
against the paper's 1.5 × 10⁹ rays in 61 s on a GTX 880M, and the scene and settings of `make
bench-peers` (its segments/s beside the CPU peers' in the README); then checks that only a real
GPU exercises at scale: every batch's energy ledger closes exactly with large dispatches (64-bit
tallies under load), the black-sphere and inverse-square truths hold, and the same seed gives the
same tallies as llvmpipe would (determinism is per device: compare runs of one device).
Prints the device line so that every number is tied to the card that gave it.
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

from .. import Material, PointLamp, Scene, trace
from ..core.geometry.triangles import triangle_solid_angle_sr
from ..core.settings import MAX_DISPATCH_PHOTONS
from ..gpu.packing import BVH_WIDTH_ENV
from ..scenes.paper import complex_scene
from ..scenes.primitives import grid_plane, icosphere
from .report import machine_line, table

PAPER_PHOTONS_PER_S = 1.5e9 / 61.0   # GPUFlux on a 2014 GTX 880M (the paper's section 3)
DISPATCH = MAX_DISPATCH_PHOTONS       # photons per dispatch: well under 100 ms on a current GPU


def bench_rows(photons):
    scene = complex_scene()
    rows, last = [], None
    # binary and 4-wide BVH nodes (gpu/packing.py bvh_width): on llvmpipe wide nodes did not pay
    for spectral, width in (("auto", "2"), ("auto", "4"), ("full", "2")):
        os.environ[BVH_WIDTH_ENV] = width
        trace(scene, photons=1 << 20, seed=9, spectral=spectral, dispatch_photons=DISPATCH)  # compile, JIT
        t0 = time.perf_counter()
        res = trace(scene, photons=photons, seed=1, spectral=spectral, dispatch_photons=DISPATCH,
                    batches=max(16, photons // (1 << 26)))
        wall = time.perf_counter() - t0
        rate = photons / res.timings["trace_s"]
        rows.append((f"{res.spectral_strategy}, BVH width {width}", f"{photons:.2e}", f"{res.timings['trace_s']:.3f}", f"{wall:.3f}",
                     f"{rate:.3e}", f"{res.segments / res.timings['trace_s']:.3e}", f"{rate / PAPER_PHOTONS_PER_S:.1f}",
                     f"{res.ledger_residual():.1e}"))
        last = res
    os.environ.pop(BVH_WIDTH_ENV, None)
    return rows, last


def checks(photons=10**8):
    """(name, passed, detail) of the GPU-scale checks."""
    out = []
    v, f = icosphere(1.0, 4, inward=True)
    scene = Scene()
    scene.add_mesh("sphere", v, f, Material("black", reflectance=0.0), per_face=True)
    scene.add_lamp(PointLamp((0.1, -0.05, 0.2), power=100.0))
    res = trace(scene, photons=photons, seed=3, dispatch_photons=DISPATCH)
    out.append(("black sphere absorbs everything", res.ledger["escaped"] == 0.0 and
                abs(res.ledger["absorbed"] - 100.0) < 1e-9, f"absorbed {res.ledger['absorbed']:.12f} W"))
    scene = Scene()
    gv, gf = grid_plane(8.0, 8.0, 8, 8)
    scene.add_mesh("plane", gv, gf, Material("black", reflectance=0.0), per_face=True)
    lamp = scene.add_lamp(PointLamp((0.3, -0.2, 2.0), power=500.0))
    res = trace(scene, photons=photons, seed=4, dispatch_photons=DISPATCH, batches=32)
    truth = 500.0 / (4 * np.pi) * triangle_solid_angle_sr(gv[gf], lamp.position)
    z = (res.total("plane", per_face=True) - truth) / res.total_stderr("plane", per_face=True)
    out.append(("inverse-square law per face (|z| < 4)", bool(np.abs(z).max() < 4.0), f"max |z| {np.abs(z).max():.2f}"))
    again = trace(scene, photons=photons, seed=4, dispatch_photons=DISPATCH // 4, batches=32)
    same = np.array_equal(again.absorbed("plane", per_face=True), res.absorbed("plane", per_face=True))
    out.append(("same seed, other dispatch size: bit-identical", same, ""))
    return out


def peers_scene_row(seconds=10.0) -> tuple:
    """The scene and settings of `make bench-peers` (benchmarks/peers.py), traced for about
    ``seconds``: its segments/s stand beside the CPU peers' numbers in the README's table."""
    from .peers import measure_engine
    run = measure_engine("greenflux", seconds=seconds)
    rate = run.photons / run.seconds
    return (f"bench-peers scene ({run.version.split('(')[-1].rstrip(')')})", f"{run.photons:.2e}", f"{run.seconds:.3f}",
            "", f"{rate:.3e}", f"{run.segments / run.seconds:.3e}", "", "")


def run(photons=int(1.5e9)) -> str:
    rows, res = bench_rows(photons)
    rows.append(peers_scene_row())
    text = [machine_line(res), "",
            table(("spectral", "photons", "trace s", "wall s", "photons/s", "segments/s", "× paper GPU", "ledger residual"),
                  rows), ""]
    text.append(table(("check", "passed", "detail"), [(n, "yes" if ok else "NO", d) for n, ok, d in checks()]))
    return "\n".join(text)


if __name__ == "__main__":
    print(run(int(float(sys.argv[1])) if len(sys.argv) > 1 else int(1.5e9)))
