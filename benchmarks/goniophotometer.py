"""`python -m greenflux goniophotometer`: the paper's virtual goniophotometer (its Figures 9-10).

One photometric lamp sits at the centre of a black sphere of sensor faces. Each face's absorbed
power over its solid angle Ω is the mean radiant intensity over it; times the SPD's luminous
efficacy K it is candela. The reference for each face is the lamp's exact mean candela over the
face (the bilinear candela model integrated over the face's solid angle by a 400-point rule per
face), so the mean squared error is Monte Carlo variance alone and falls as 1/N; the error against
the file's candela at the face centres adds the sphere's discretisation, which stays.
"""

from __future__ import annotations

import time

import numpy as np

from .. import Material, Scene, SpectralGrid, trace
from ..core.geometry.triangles import triangle_midpoint_rule, triangle_solid_angle_sr
from ..core.light.lamp_output import luminous_efficacy_lm_w
from ..core.light.photometric_lamp import PhotometricLamp
from ..scenes.primitives import icosphere
from .report import machine_line, table

WAVELENGTHS = (380, 780, 100)  # the visible in 4 buckets: candela need no spectral detail


def sphere_scene(photometry, spectrum=None, radius_m=5.0, subdivisions=4):
    """Black inward sphere around a lamp at the origin, hung as in a room."""
    lamp = PhotometricLamp(photometry, (0.0, 0.0, 0.0), spectrum=spectrum)
    v, f = icosphere(radius_m, subdivisions)
    scene = Scene()
    scene.add_mesh("goniophotometer", v, f, Material("black", reflectance=0.0), per_face=True)
    scene.add_lamp(lamp)
    return scene, lamp, v[f]


def face_reference_candela(lamp, tris) -> tuple[np.ndarray, np.ndarray]:
    """(mean candela over each face's solid angle, candela at each face's centre direction)."""
    a, b = triangle_midpoint_rule(20).T
    mean = np.empty(len(tris))
    for i, t in enumerate(tris):
        p = t[0] + np.outer(a, t[1] - t[0]) + np.outer(b, t[2] - t[0])
        r = np.linalg.norm(p, axis=1)
        u = p / r[:, None]
        cos_incidence = np.abs(np.sum(u * np.cross(t[1] - t[0], t[2] - t[0]), axis=1)) / np.linalg.norm(
            np.cross(t[1] - t[0], t[2] - t[0]))
        w = cos_incidence / r**2  # dΩ per unit area
        c, g = _angles(u)
        mean[i] = np.sum(lamp.table.value(c, g) * w) / np.sum(w)
    centre = tris.mean(axis=1)
    c, g = _angles(centre / np.linalg.norm(centre, axis=1)[:, None])
    return mean, lamp.table.value(c, g)


def _angles(u):
    """(C, γ) in degrees of world unit vectors for a lamp with the default orientation."""
    gamma = np.degrees(np.arccos(np.clip(-u[:, 2], -1.0, 1.0)))
    c = np.mod(np.degrees(np.arctan2(u[:, 1], u[:, 0])), 360.0)
    return c, gamma


def measure(photometry, photon_counts, seed=1, spectrum=None, subdivisions=4):
    """Rows (photons, MSE vs exact face means cd², RMS cd, MSE vs file at centres, trace s, mean
    z² of the faces against their reported standard errors), the peak candela and the last result."""
    scene, lamp, tris = sphere_scene(photometry, spectrum, subdivisions=subdivisions)
    grid = SpectralGrid(*WAVELENGTHS)
    omega = triangle_solid_angle_sr(tris, lamp.position)
    k_lm_w = luminous_efficacy_lm_w(lamp._spd(grid))
    exact, at_centre = face_reference_candela(lamp, tris)
    rows = []
    for i, n in enumerate(photon_counts):
        t0 = time.perf_counter()
        res = trace(scene, photons=n, seed=seed + i, wavelengths=WAVELENGTHS, max_depth=1)
        seconds = time.perf_counter() - t0
        cd = res.total("goniophotometer", per_face=True) / omega * k_lm_w
        sigma = res.total_stderr("goniophotometer", per_face=True) / omega * k_lm_w
        lit = sigma > 0
        mse = float(np.mean((cd - exact) ** 2))
        z2 = float(np.mean(((cd - exact)[lit] / sigma[lit]) ** 2))
        rows.append((n, mse, float(np.sqrt(mse)), float(np.mean((cd - at_centre) ** 2)), seconds, z2))
    return rows, float(exact.max()), res


def run(photon_counts=(10**5, 10**6, 10**7, 10**8), preset="hps_1000w_reflector", plot=None) -> str:
    from ..core.light.lamp_presets import lamp_preset
    p = lamp_preset(preset)
    rows, peak, res = measure(p.photometry, photon_counts, spectrum=p.spectrum)
    out = [f"Virtual goniophotometer (paper Fig. 9-10): {preset}, black sphere of 5120 faces, r = 5 m;",
           f"peak {peak:,.0f} cd. {machine_line(res)}", ""]
    body = [(f"{n:.0e}", f"{mse:.4g}", f"{rms:.4g}", f"{100 * rms / peak:.3g} %", f"{mse * n:.4g}",
             f"{file_mse:.4g}", f"{z2:.3f}", f"{s:.2f}") for n, mse, rms, file_mse, s, z2 in rows]
    out.append(table(("photons", "MSE cd²", "RMS cd", "RMS/peak", "MSE × N", "MSE vs file cd²", "mean z²", "s"),
                     body))
    if plot:
        _plot(rows, plot, preset)
        out.append(f"\nplot: {plot}")
    return "\n".join(out)


def _plot(rows, path, preset):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    n = np.array([r[0] for r in rows], dtype=float)
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.loglog(n, [r[1] for r in rows], "o-", label="vs exact face means")
    ax.loglog(n, [r[3] for r in rows], "s--", label="vs file candela at face centres")
    ax.loglog(n, rows[0][1] * n[0] / n, ":", label="1/N")
    ax.set_xlabel("photons")
    ax.set_ylabel("MSE (cd²)")
    ax.set_title(f"Virtual goniophotometer: {preset}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
