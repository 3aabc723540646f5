"""`python -m greenflux scaling`: how cost grows with triangles, instances, photons and buckets.

Tables (printed): BVH build time, trace speed and traversal work (BVH node visits and triangle
tests per ray segment, counted by the shader) against triangle count, for two kinds of scene: the
same 120 spheres tessellated ever finer (2.4 × 10^3 to 9.8 × 10^6 triangles: the light sees the
same shapes, so only the tree's depth should add work, about log n) and random small triangles in a
box over a ground (10^3 to 10^6: here the cloud itself grows denser, and a ray that crosses a thin
cloud of N boxes meets on the order of N^(1/3) of them); bytes of GPU state per triangle; a field
of instanced plants from 1 000 to 20 000 plants of 3084 triangles each (scenes/hectare.py: memory
grows with the unique triangles); photons per second against photon count and bucket count on the
paper's complex scene. Every timed trace follows a small warm-up trace of the same shader
(llvmpipe JITs on first dispatch).
"""

from __future__ import annotations

import time
from datetime import datetime

import numpy as np

from .. import Material, Scene, SpotLamp, trace
from ..core.daylight.daylight_lamps import sun_and_sky
from ..scenes.hectare import hectare_scene
from ..scenes.paper import complex_scene
from ..scenes.primitives import grid_plane, icosphere
from .report import machine_line, table


def timed_trace(scene, photons, **kw):
    """A trace after a small warm-up with the same settings: llvmpipe compiles (JITs) a shader on
    its first dispatch, which must not count as tracing."""
    trace(scene, photons=min(photons, 2000), seed=12345, **kw)
    return trace(scene, photons=photons, seed=1, **kw)


def random_triangles(n, seed=1, size_m=10.0):
    """n triangles of about 2 cm in a size³ box above the ground: a canopy-like soup."""
    rng = np.random.default_rng(seed)
    centres = rng.uniform([-size_m / 2, -size_m / 2, 0.1], [size_m / 2, size_m / 2, size_m / 2], (n, 1, 3))
    return centres + rng.normal(0.0, 0.01, (n, 3, 3))


def sphere_field(subdivisions, spheres=120, seed=3):
    """``spheres`` grey spheres of 0.25 m radius at random in a 10 × 10 × 3 m box over a ground,
    each an icosphere of 20 · 4^subdivisions triangles, under a 1000 W spot: the same scene for
    the light at every tessellation."""
    rng = np.random.default_rng(seed)
    unit_v, unit_f = icosphere(0.25, subdivisions)
    centres = rng.uniform([-5, -5, 0.3], [5, 5, 3.3], (spheres, 3))
    vertices = (unit_v[None] + centres[:, None]).reshape(-1, 3)
    faces = (unit_f[None] + len(unit_v) * np.arange(spheres)[:, None, None]).reshape(-1, 3)
    scene = Scene()
    scene.add_mesh("spheres", vertices, faces, Material("grey", 0.5))
    return _over_ground(scene)


def _over_ground(scene):
    gv, gf = grid_plane(12.0, 12.0, 1, 1)
    scene.add_mesh("ground", gv, gf, Material("ground", 0.2))
    scene.add_lamp(SpotLamp((0, 0, 8.0), (0, 0, -1), 40.0, power=1000.0))
    return scene


def _cost_row(label, scene, photons):
    """Trace with the work counters on (the counted shader variant runs at the uncounted one's
    speed within the machine's scatter); the BVH build time is the timed trace's own (the
    scene's second build in the process: the warm-up trace built it first)."""
    res = timed_trace(scene, photons, count_traversal=True)
    n, seg, build_s = scene.triangle_count, res.segments, res.timings["bvh_build_s"]
    state = res.memory["bvh_nodes"] + res.memory["triangles"] + res.memory["triangle_info"]
    return (label, f"{n:,}", f"{build_s:.3f}", f"{photons / res.timings['trace_s']:.3g}",
            f"{seg / res.timings['trace_s']:.3g}", f"{seg / photons:.3f}",
            f"{res.traversal['node_visits'] / seg:.1f}", f"{res.traversal['triangle_tests'] / seg:.1f}",
            f"{state / n:.1f}")


COST_COLUMNS = ("scene", "triangles", "BVH build s", "photons/s", "segments/s", "segments/photon",
                "node visits/segment", "triangle tests/segment", "GPU bytes/triangle")


def tessellation_rows(levels, photons):
    return [_cost_row(f"spheres, {s} subdivisions", sphere_field(s), photons) for s in levels]


def triangle_rows(counts, photons):
    rows = []
    for n in counts:
        tris = random_triangles(n)
        scene = Scene()
        scene.add_mesh("soup", tris.reshape(-1, 3), np.arange(3 * n).reshape(-1, 3), Material("leafy", 0.1, 0.05))
        rows.append(_cost_row("random soup", _over_ground(scene), photons))
    return rows


def instance_rows(counts, photons):
    rows = []
    lamps = sun_and_sky(52.0, 4.4, datetime(2026, 6, 21, 12, 0), tz="Europe/Amsterdam", sky="cie_type_12")
    for n in counts:
        t0 = time.perf_counter()
        scene = hectare_scene(n, lamps=lamps)
        build_s = time.perf_counter() - t0
        res = timed_trace(scene, photons, spectral="sampled")
        rows.append((f"{n:,}", f"{scene.triangle_count:.3g}", f"{build_s:.2f}", f"{res.timings['pack_s'] + res.timings['bvh_build_s']:.2f}",
                     f"{res.memory['total'] / 2**20:.1f}", f"{(res.memory['triangles'] + res.memory['bvh_nodes']) / 2**20:.2f}",
                     f"{res.memory['instances'] / 2**20:.2f}", f"{photons / res.timings['trace_s']:.3g}",
                     f"{res.timings['peak_rss_mb']:.0f}"))
    return rows, res


def photon_bucket_rows(photon_counts, widths):
    scene = complex_scene(cubes=2000)
    rows = []
    for n in photon_counts:
        res = timed_trace(scene, n, spectral="full")
        rows.append(("photons", f"{n:.0e}", "100", f"{n / res.timings['trace_s']:.3g}"))
    for w in widths:
        res = timed_trace(scene, photon_counts[0], spectral="full", wavelengths=(300, 800, w))
        rows.append(("buckets", f"{photon_counts[0]:.0e}", f"{res.grid.n_buckets}", f"{photon_counts[0] / res.timings['trace_s']:.3g}"))
    return rows, res


def run(triangles=(10**3, 10**4, 10**5, 10**6), instances=(1_000, 5_000, 20_000), photons=200_000,
        subdivisions=(0, 1, 2, 3, 4, 5, 6)) -> str:
    out = ["## Scaling", ""]
    out.append(table(COST_COLUMNS, tessellation_rows(subdivisions, photons) + triangle_rows(triangles, photons)))
    rows, res = instance_rows(instances, photons)
    out += ["", table(("plants", "triangles in the field", "scene build s", "pack + BVH s", "GPU MiB", "geometry MiB",
                       "instance records MiB", "photons/s", "process peak RSS MiB"), rows)]
    rows, res2 = photon_bucket_rows((10**5, 10**6), (50, 20, 10, 5, 1))
    out += ["", table(("varied", "photons", "buckets", "photons/s (full)"), rows), "", machine_line(res2)]
    return "\n".join(out)
