"""`python -m greenflux sensor-study`: time to a PPFD map, photons alone against shadow rays.

The demo compartment (scenes/greenhouse.py) under its four LED toplights (point-like photometric
luminaires, I ∝ cos^1.5 γ) or its four Lambertian LED bars, full spectrum (PROSPECT-D tomato
leaves): two PPFD grids of 8 × 4 cells, one 0.1 m above each bench's canopy (as in the demo) and
one among the leaves (bench top + 0.1 m, shaded by them). Each configuration is traced with the
same photons; the figure of merit is FOM = 1 / (relative error² × trace seconds) of the cells'
PPFD, higher is better (median and worst cell over the cells with light).
"""

from __future__ import annotations

import numpy as np

from .. import trace
from ..core.geometry.sensor import sensor_grid
from ..scenes import greenhouse_geometry as geometry
from ..scenes.greenhouse import greenhouse_scene
from .report import machine_line, table

CANOPY_HEIGHT_M = geometry.BENCH_HEIGHT_M + 0.1
# (sensor_direct, sensor_points); None: the default point count (gpu/sensor_direct.py auto_points)
CONFIGURATIONS = (("photons", None), ("shadow_rays", 4), ("shadow_rays", 16), ("shadow_rays", 64),
                  ("shadow_rays", None))


def scene_with_canopy_grids(lamps: str):
    scene = greenhouse_scene(lamps=lamps)
    for b, y in enumerate(geometry.BENCH_Y_M, start=1):
        scene.add_sensor(f"canopy grid {b}", *sensor_grid(geometry.BENCH_SIZE_M[0], geometry.BENCH_SIZE_M[1], 8, 4,
                                                           height_m=CANOPY_HEIGHT_M, centre=(0.0, y)))
    return scene


def cell_errors(res, prefix: str) -> np.ndarray:
    """Relative standard errors of the PPFD of the lit cells of the grids named ``prefix``…"""
    value = np.concatenate([res.ppfd(n) for n in res.sensors if n.startswith(prefix)])
    err = np.concatenate([res.ppfd_stderr(n) for n in res.sensors if n.startswith(prefix)])
    lit = value > 1e-3 * value.max()
    return err[lit] / value[lit]


def run(photons: int = 2 * 10**5, lamps=("toplights", "bars")) -> str:
    rows, device = [], None
    for kind in lamps:
        scene = scene_with_canopy_grids(kind)
        for mode, points in CONFIGURATIONS:
            options = {"sensor_direct": mode} | ({"sensor_points": points} if points else {})
            trace(scene, photons=2000, seed=1, **options)  # compile and JIT warm-up
            res = trace(scene, photons=photons, seed=3, **options)
            device = device or machine_line(res)
            t = res.timings["trace_s"]
            used = res.features.get("SENSOR_POINTS")
            label = mode if used is None else f"{mode}, {used} points" + ("" if points else " (default)")
            row = [kind, label, t]
            for prefix in ("PAR grid", "canopy grid"):
                rel = cell_errors(res, prefix)
                row += [float(np.median(rel)), 1.0 / (np.median(rel) ** 2 * t), 1.0 / (rel.max() ** 2 * t)]
            rows.append(row)
    head = ["lamps", "sensors' direct light", "trace s",
            "above canopy: median rel err", "FOM median", "FOM worst",
            "in canopy: median rel err", "FOM median", "FOM worst"]
    return (f"PPFD maps of the demo compartment, {photons:.2g} photons, full spectrum\n{device}\n"
            "FOM = 1/(rel err² · s) of the cells' PPFD: higher is better\n\n" + table(head, rows))
