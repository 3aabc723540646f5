"""`python -m greenflux bench`: the paper's complex scene (Figure 11) at 100 spectral buckets.

2000 cubes of 10 cm at random in a 5 m box above a 5 × 5 m ground, a 1000 W spot 10 m above with
a 30° full cone, every surface reflectance 0.5, depth 10. Prints throughput, BVH build time,
memory and the energy ledger for each photon count and spectral strategy.
"""

from __future__ import annotations

import time

from .. import trace
from ..scenes.paper import complex_scene
from .report import machine_line, peak_rss_mb, table

WAVELENGTHS = (300, 800, 5)  # 100 buckets


def run(photon_counts=(10**6, 10**7), strategies=("auto", "full")) -> str:
    t0 = time.perf_counter()
    scene = complex_scene()
    build_s = time.perf_counter() - t0
    out = [f"paper complex scene: {len(scene.meshes)} objects, {scene.triangle_count} triangles, "
           f"{WAVELENGTHS[0]}-{WAVELENGTHS[1]} nm at {WAVELENGTHS[2]} nm (100 buckets), depth 10 "
           f"(scene built in {build_s:.2f} s)"]
    rows, ledgers, device = [], [], None
    for strategy in strategies:
        warm = trace(scene, photons=2000, seed=1, wavelengths=WAVELENGTHS, spectral=strategy)  # compile + JIT
        out.append(f"{warm.spectral_strategy}: shader compiled in {warm.timings['compile_s']:.3f} s (first use)")
        for photons in photon_counts:
            res = trace(scene, photons=photons, max_depth=10, seed=1, wavelengths=WAVELENGTHS, spectral=strategy)
            device = device or machine_line(res)
            t = res.timings
            rows.append([res.spectral_strategy, f"{photons:.0e}", photons / t["trace_s"], res.segments / t["trace_s"],
                         res.segments / photons, t["trace_s"], t["bvh_build_s"], t["compile_s"],
                         t["gpu_bytes"] / 2**20, peak_rss_mb(), res.ledger_residual()])
            ledgers.append(f"ledger, {res.spectral_strategy}, {photons:.0e} photons:\n{res.summary()}")
    out.append(device)
    out.append(table(["spectral", "photons", "photons/s", "segments/s", "segments/photon", "trace s",
                      "BVH build s", "compile s", "GPU MiB", "peak RSS MiB", "ledger residual"], rows))
    out += ledgers
    return "\n\n".join(out)
