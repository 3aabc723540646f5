"""`python -m greenflux spectral-study`: which spectral strategy gives the lowest error per second.

"full": every photon carries all buckets (one deposit per bucket per hit); "sampled": each photon
carries one bucket drawn from its lamp's spectrum (one deposit per hit); "grey" (auto, grey scenes
only): one channel per lamp spectrum, exact. Figure of merit: 1 / (relative error² × trace time),
higher is better, for three figures users read: a per-bucket absorbed spectrum, per-object totals,
and the scene total.

Scenes: the paper's complex scene with 500 cubes, (a) grey 0.5 under an equal-energy lamp;
(b) "leafy": cubes with a leaf-shaped R/T (low in blue and red, a green bump, high beyond a red
edge at 700 nm: a synthetic shape, not measured data) under a blue+red LED (Ohno 2005 model via
colour-science).
"""

from __future__ import annotations

import colour
import numpy as np

from .. import Material, Spectrum, trace
from ..scenes.paper import complex_scene
from .report import machine_line, table

WAVELENGTHS = (300, 800, 5)


def leaf_shape_spectra():
    nm = np.arange(300.0, 801.0, 5.0)
    green = np.exp(-((nm - 550.0) / 35.0) ** 2)
    red_edge = 1.0 / (1.0 + np.exp(-(nm - 705.0) / 12.0))
    r = 0.05 + 0.10 * green + 0.40 * red_edge
    t = 0.02 + 0.08 * green + 0.45 * red_edge
    return Spectrum(nm, r, name="leaf-shaped R"), Spectrum(nm, t, name="leaf-shaped T")


def scenes():
    grey = complex_scene(cubes=500, seed=7)
    leafy = complex_scene(cubes=500, seed=7)
    r, t = leaf_shape_spectra()
    leaf = Material("leaf-shaped", reflectance=r, transmittance=t)
    for mesh in leafy.meshes[1:]:
        mesh.material = leaf
    led = colour.sd_multi_leds([450, 660], half_spectral_widths=[20, 20], peak_power_ratios=[0.3, 1.0])
    leafy.lamps[0].spectrum = Spectrum.from_sd(led, name="blue+red LED (Ohno 2005)")
    return {"grey": grey, "leafy": leafy}


def figures(res):
    lit = res.ledger_spectral["emitted"] > 1e-3 * res.ledger_spectral["emitted"].max()
    spectrum = res.absorbed("ground")[lit]
    spectrum_err = np.median(res.stderr("ground")[lit] / spectrum)
    cubes = [n for n in res.objects if n != "ground" and res.total(n) > 0]
    totals = np.array([res.total(n) for n in cubes])
    object_err = np.median(np.array([res.total_stderr(n) for n in cubes]) / totals)
    total_err = res.ledger_stderr["absorbed"] / res.ledger["absorbed"]
    return spectrum_err, object_err, total_err


def run(photons: int = 4 * 10**5) -> str:
    rows, device = [], None
    for scene_name, scene in scenes().items():
        for strategy in ("auto", "full", "sampled"):
            trace(scene, photons=2000, seed=1, wavelengths=WAVELENGTHS, spectral=strategy)  # compile + JIT warm-up
            res = trace(scene, photons=photons, seed=3, wavelengths=WAVELENGTHS, spectral=strategy)
            device = device or machine_line(res)
            t = res.timings["trace_s"]
            errs = figures(res)
            used = res.spectral_strategy if strategy == res.spectral_strategy else f"{strategy} → {res.spectral_strategy}"
            rows.append([scene_name, used, t, *errs, *[1.0 / (e * e * t) for e in errs]])
    head = ["scene", "strategy", "trace s", "rel err: ground spectrum/bucket", "rel err: object total",
            "rel err: scene total", "FOM spectrum", "FOM objects", "FOM total"]
    return (f"spectral strategies, {photons:.2g} photons, {WAVELENGTHS[0]}-{WAVELENGTHS[1]} nm at "
            f"{WAVELENGTHS[2]} nm\n{device}\nFOM = 1/(rel err² · s): higher is better\n\n" + table(head, rows))
