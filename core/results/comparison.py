"""Two designs compared: the sensor grids both traces have, figure by figure, on one scale.

Per sensor present in both (same name, same number of cells): mean PPFD of each with its error,
the ratio B/A with its error (the traces are independent: relative errors add in quadrature,
first order), uniformity min/avg and min/max, DLI over the photoperiod, and the lamps' PPF per
electrical watt where every lamp states its electrical power (else None). The PDF
(:func:`write_comparison_pdf`) draws each shared grid as A and B on one colour scale and their
difference B - A on a diverging scale centred on zero.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..plant.plant_figures import dli_mol_m2_d
from .report_pdf import A4_IN, _text_page, lamp_schedule


def ppf_per_electrical_w(scene, grid) -> float | None:
    """µmol/J: the lamps' PPF over their electrical power, where every lamp states it."""
    schedule = lamp_schedule(scene, grid)
    if not schedule or any(not g["electrical_w"] for g in schedule):
        return None
    return sum(g["count"] * g["ppf_umol_s"] for g in schedule) / sum(g["count"] * g["electrical_w"] for g in schedule)


def sensor_comparison(result_a, result_b, name: str, photoperiod_h: float) -> dict:
    """The figures of sensor ``name`` in both results, their ratio and its standard error."""
    a, b = (float(r.ppfd(name, per_face=False)) for r in (result_a, result_b))
    sa, sb = (float(r.ppfd_stderr(name, per_face=False)) for r in (result_a, result_b))
    ratio = b / a if a > 0 else math.nan
    ratio_se = abs(ratio) * math.hypot(sa / a, sb / b) if a > 0 and b > 0 else math.nan
    out = {"sensor": name, "ratio_b_a": ratio, "ratio_stderr": ratio_se}
    for key, res, mean, se in (("a", result_a, a, sa), ("b", result_b, b, sb)):
        u_avg, u_max = res.uniformity(name)
        out[key] = {"ppfd_umol_m2_s": mean, "ppfd_stderr_umol_m2_s": se, "uniformity_min_avg": float(u_avg),
                    "uniformity_min_max": float(u_max), "dli_mol_m2_d": float(dli_mol_m2_d(mean, photoperiod_h))}
    return out


def shared_sensors(result_a, result_b) -> list[str]:
    """Sensors of both results with the same number of cells, in A's order."""
    return [n for n in result_a.sensors if n in result_b.sensors
            and len(result_a.ppfd(n)) == len(result_b.ppfd(n))]


def compare(result_a, scene_a, result_b, scene_b, photoperiod_h: float = 16.0) -> dict:
    """The comparison document (module docstring); JSON-ready."""
    return {"photoperiod_h": photoperiod_h,
            "ppf_per_electrical_w": {"a": ppf_per_electrical_w(scene_a, result_a.grid),
                                     "b": ppf_per_electrical_w(scene_b, result_b.grid)},
            "sensors": [sensor_comparison(result_a, result_b, n, photoperiod_h)
                        for n in shared_sensors(result_a, result_b)],
            "only_in_a": [n for n in result_a.sensors if n not in result_b.sensors],
            "only_in_b": [n for n in result_b.sensors if n not in result_a.sensors]}


def _map(fig, rect, sensor, values, cmap, lo, hi, title, label):
    from matplotlib.collections import PolyCollection
    from mpl_toolkits.axes_grid1 import make_axes_locatable
    ax = fig.add_axes(rect)
    tris = sensor.triangles[:, :, :2]
    polys = PolyCollection(tris, array=np.asarray(values)[sensor.cells], cmap=cmap, edgecolors="face",
                           linewidths=0.6, antialiased=False)
    polys.set_clim(lo, hi if hi > lo else lo + 1.0)
    ax.add_collection(polys)
    ax.set_xlim(tris[..., 0].min(), tris[..., 0].max())
    ax.set_ylim(tris[..., 1].min(), tris[..., 1].max())
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=10)
    ax.tick_params(labelsize=7)
    fig.colorbar(polys, cax=make_axes_locatable(ax).append_axes("right", size="3%", pad=0.08)).set_label(label, fontsize=8)


def write_comparison_pdf(path, comparison: dict, labels: tuple[str, str], result_a, scene_a, result_b,
                         png_dir=None) -> Path:
    """The comparison as a PDF: a summary page, then per shared sensor A, B and B - A maps; with
    ``png_dir`` also each page as ``comparison-page-<n>.png`` there."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    from matplotlib.backends.backend_pdf import PdfPages
    from matplotlib.figure import Figure

    path = Path(path)
    la, lb = labels
    rows = []
    for c in comparison["sensors"]:
        a, b = c["a"], c["b"]
        rows += [(c["sensor"], f"B/A = {c['ratio_b_a']:.4f} ± {c['ratio_stderr']:.2g}"),
                 ("  mean PPFD", f"A {a['ppfd_umol_m2_s']:.4g} ± {a['ppfd_stderr_umol_m2_s']:.2g},  "
                                 f"B {b['ppfd_umol_m2_s']:.4g} ± {b['ppfd_stderr_umol_m2_s']:.2g} µmol m⁻² s⁻¹"),
                 ("  uniformity min/avg", f"A {a['uniformity_min_avg']:.3f},  B {b['uniformity_min_avg']:.3f}"),
                 ("  uniformity min/max", f"A {a['uniformity_min_max']:.3f},  B {b['uniformity_min_max']:.3f}"),
                 ("  DLI", f"A {a['dli_mol_m2_d']:.3g},  B {b['dli_mol_m2_d']:.3g} mol m⁻² d⁻¹ "
                           f"({comparison['photoperiod_h']:g} h)")]
    eff = comparison["ppf_per_electrical_w"]
    efficacy = [("PPF per electrical W", "  ".join(f"{k.upper()} {v:.3g} µmol/J" if v else f"{k.upper()} not stated"
                                                   for k, v in eff.items()))]
    pages = []
    fig = Figure(figsize=A4_IN, dpi=100)
    _text_page(fig, "GreenFlux comparison", [("Designs", [("A", la), ("B", lb)]), ("Lamps", efficacy),
                                             ("Sensor grids (± 1σ)", rows or [("", "no sensor grid in both")])])
    pages.append(fig)
    sensors = {s.name: s for s in scene_a.sensors}
    for c in comparison["sensors"]:
        name = c["sensor"]
        a, b = np.asarray(result_a.ppfd(name)), np.asarray(result_b.ppfd(name))
        lo, hi = float(min(a.min(), b.min())), float(max(a.max(), b.max()))
        d = b - a
        span = float(np.abs(d).max()) or 1.0
        fig = Figure(figsize=A4_IN, dpi=100)
        fig.text(0.08, 0.96, f"{name}: PPFD (µmol m⁻² s⁻¹)", fontsize=13, weight="bold", va="top")
        unit = "µmol m⁻² s⁻¹"
        _map(fig, (0.08, 0.64, 0.80, 0.26), sensors[name], a, "viridis", lo, hi, f"A: {la}", unit)
        _map(fig, (0.08, 0.35, 0.80, 0.26), sensors[name], b, "viridis", lo, hi, f"B: {lb} (same scale)", unit)
        _map(fig, (0.08, 0.06, 0.80, 0.26), sensors[name], d, "RdBu", -span, span, "B - A", unit)
        pages.append(fig)
    with PdfPages(path, metadata={"Title": "GreenFlux comparison", "Creator": "GreenFlux"}) as pdf:
        for fig in pages:
            pdf.savefig(fig)
    if png_dir is not None:
        for i, fig in enumerate(pages, 1):
            fig.savefig(Path(png_dir) / f"comparison-page-{i}.png", dpi=80)
    return path
