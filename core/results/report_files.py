"""Report files of a trace: ``results.json``, ``results.csv`` and one spectrum chart per object.

bpy-free: the Blender side (``python -m greenflux run``, the demo) passes a :class:`TraceResult`
and the objects to report as ``(result name, object name, is_instance)``; the result name is the
key the trace used (an instance's name differs from its object's). Powers are W per bucket, chart
values W/nm (bucket power / bucket width), photon figures µmol/s of PAR (400-700 nm, McCree 1972).
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import re
from pathlib import Path

import numpy as np

from .file_set import file_set
from ..plant.par import par_photon_flux_umol_s

JSON_NAME, CSV_NAME = "results.json", "results.csv"
FORMAT_VERSION = 1
_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")
# Names Windows refuses as file stems whatever the extension.
_RESERVED = {"CON", "PRN", "AUX", "NUL", *(f"COM{i}" for i in range(1, 10)), *(f"LPT{i}" for i in range(1, 10))}
_MAX_STEM = 80


def _digest(name: str) -> str:
    return hashlib.sha1(name.encode("utf-8", "surrogatepass")).hexdigest()[:8]


def _stem(name: str) -> str:
    """A readable file stem of portable characters (others become '_'); empty, reserved or
    over-long names get a short hash of the name."""
    stem = _UNSAFE.sub("_", name).strip("._")
    if stem.split(".")[0].upper() in _RESERVED:
        stem = stem.replace(".", "_")  # "con.txt" is as reserved as "con"
    elif stem and len(stem) <= _MAX_STEM:
        return stem
    return f"{stem[:_MAX_STEM]}-{_digest(name)}".lstrip("-")


def chart_file_names(names) -> dict[str, str]:
    """``{result name: PNG file name}``, safe on any file system and unique even where names map
    to the same stem or differ only in case (macOS and Windows file systems ignore case)."""
    out, taken = {}, set()
    for name in names:
        stem = _stem(name)
        if f"{stem}.png".lower() in taken:
            stem = f"{stem}-{_digest(name)}"
        out[name] = f"{stem}.png"
        taken.add(out[name].lower())
    return out


def _finite(x):
    """JSON has no NaN/inf: they become null."""
    values = np.asarray(x, dtype=np.float64)
    if values.ndim == 0:
        v = float(values)
        return v if math.isfinite(v) else None
    return [v if math.isfinite(v) else None for v in values.tolist()]


def _settings_dict(settings) -> dict:
    grid = settings.wavelengths
    return {"photons": settings.photons, "max_depth": settings.max_depth, "seed": settings.seed,
            "wavelengths_nm": {"start": grid.start_nm, "end": grid.end_nm, "width": grid.width_nm},
            "min_power": settings.min_power, "roulette": settings.roulette, "spectral": settings.spectral,
            "batches": settings.batches}


def plant_entry(result, name) -> dict:
    """Absorbed PPF and YPF of an object with their exact errors, and its net CO₂ assimilation
    (core/plant/photosynthesis.py defaults, 25 °C): per face averaged by area where the object has
    per-face tallies (the light response is not linear), else at the object's mean YPF per m²."""
    entry = {"absorbed_par_umol_s_stderr": _finite(result.ppf_umol_s(name, stderr=True)),
             "absorbed_ypf_umol_s": _finite(result.ypf_umol_s(name)),
             "absorbed_ypf_umol_s_stderr": _finite(result.ypf_umol_s(name, stderr=True))}
    area, face_areas = result.areas_m2.get(name, (0.0, None))
    if area > 0:
        if face_areas is not None and face_areas.sum() > 0:
            a = result.assimilation_umol_co2_m2_s(name, per_face=True)
            entry["assimilation_umol_co2_m2_s"] = _finite(float(np.sum(a * face_areas) / face_areas.sum()))
        else:
            entry["assimilation_umol_co2_m2_s"] = _finite(float(result.assimilation_umol_co2_m2_s(name, per_face=False)))
    return entry


def results_dict(result, objects) -> dict:
    """The content of ``results.json``: every figure with its 1-sigma standard error.

    ``objects``: iterable of ``(result name, object name, is_instance)``, the objects to report.
    """
    grid = result.grid
    entries = {}
    for name, object_name, is_instance in objects:
        spectrum, spectrum_err = result.absorbed(name), result.stderr(name)
        entries[name] = {
            "object_name": object_name, "is_instance": bool(is_instance),
            "absorbed_w": _finite(result.total(name)), "absorbed_stderr_w": _finite(result.total_stderr(name)),
            "absorbed_par_umol_s": _finite(par_photon_flux_umol_s(grid, spectrum)),
            **plant_entry(result, name),
            "spectrum_w": _finite(spectrum), "spectrum_stderr_w": _finite(spectrum_err),
        }
    return {
        "format": "greenflux-results", "format_version": FORMAT_VERSION,
        "units": {"absorbed_w": "W", "spectrum_w": "W per bucket", "wavelengths_nm": "nm (bucket centres)",
                  "absorbed_par_umol_s": "µmol/s, 400-700 nm", "absorbed_ypf_umol_s": "µmol/s, McCree RQE weighted",
                  "assimilation_umol_co2_m2_s": "µmol CO2 m⁻² s⁻¹ (object mean, default leaf parameters)",
                  "ledger": "W", "timing": "s"},
        "objects": entries,
        "wavelengths_nm": _finite(grid.centres_nm), "bucket_edges_nm": _finite(grid.edges_nm),
        "ledger": {k: _finite(v) for k, v in result.ledger.items()},
        "ledger_stderr": {k: _finite(v) for k, v in result.ledger_stderr.items()},
        "ledger_residual": _finite(result.ledger_residual()),
        "lamp_power_w": _finite(np.sum(result.lamp_power_w)),
        "settings": _settings_dict(result.settings), "spectral_strategy": result.spectral_strategy,
        "photons": result.photons, "partial": result.partial, "segments": result.segments,
        "timing": {k: _finite(v) for k, v in result.timings.items()}, "device": result.device,
    }


def write_json(path, content: dict) -> Path:
    path = Path(path)
    path.write_text(json.dumps(content, indent=1, ensure_ascii=False, allow_nan=False) + "\n", encoding="utf-8")
    return path


def write_csv(path, result, objects) -> Path:
    """One row per object: name, absorbed_w, stderr_w, then the absorbed W of each bucket (the
    column names carry the bucket's range in nm)."""
    path, edges = Path(path), result.grid.edges_nm
    buckets = [f"w_{lo:g}-{hi:g}nm" for lo, hi in zip(edges[:-1], edges[1:])]
    with path.open("w", newline="", encoding="utf-8") as f:
        out = csv.writer(f)
        out.writerow(["name", "absorbed_w", "stderr_w", *buckets])
        for name, _, _ in objects:
            out.writerow([name, repr(result.total(name)), repr(result.total_stderr(name)),
                          *(repr(float(v)) for v in result.absorbed(name))])
    return path


def write_chart(path, result, name: str, object_name: str | None = None) -> Path:
    """Absorbed spectrum of one object as a PNG: W/nm per bucket (steps) with a ±1σ band."""
    import matplotlib
    matplotlib.use("Agg", force=False)  # headless; a GUI backend already chosen by a caller stays
    from matplotlib.figure import Figure

    grid = result.grid
    per_nm, err = result.absorbed(name) / grid.width_nm, result.stderr(name) / grid.width_nm
    edges = grid.edges_nm
    # Bucket averages are drawn as steps over each bucket, not as a line through the centres.
    x, y = np.repeat(edges, 2)[1:-1], np.repeat(per_nm, 2)
    e = np.repeat(err, 2)
    fig = Figure(figsize=(6.4, 3.6), dpi=100, layout="constrained")
    ax = fig.add_subplot()
    ax.fill_between(x, y - e, y + e, color="tab:green", alpha=0.3, linewidth=0, label="±1σ")
    ax.plot(x, y, color="tab:green", linewidth=1.2, label="absorbed")
    ax.set_xlim(edges[0], edges[-1])
    ax.set_ylim(0.0, max(float(np.max(y + e)), 0.0) * 1.05 or 1.0)
    ax.set_xlabel("wavelength (nm)")
    ax.set_ylabel("absorbed power (W/nm)")
    label = name if object_name in (None, name) else f"{name} ({object_name})"
    partial = " (PARTIAL)" if result.partial else ""
    ax.set_title(f"{label}: {result.total(name):.4g} ± {result.total_stderr(name):.2g} W{partial}", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    path = Path(path)
    fig.savefig(path, format="png")
    return path


def write_reports(out_dir, result, objects, charts: bool = True, extra: dict | None = None) -> dict:
    """Write ``results.json``, ``results.csv`` and (``charts``) one ``<object>.png`` per object
    into ``out_dir`` (created if needed) as one set (core.results.file_set: a failure or an interrupt leaves
    the previous set; partial results are committed with ``INCOMPLETE.txt`` saying so); ``extra``
    adds top-level JSON entries (source file, warnings). Returns ``{"json": path, "csv": path,
    "charts": {name: path}}``, the paths in ``out_dir``."""
    objects = list(objects)
    out = Path(out_dir)
    content = {**results_dict(result, objects), **(extra or {})}
    files = chart_file_names(name for name, _, _ in objects) if charts else {}
    for name, entry in content["objects"].items():
        entry["chart"] = files.get(name)
    incomplete = (f"Partial results: the trace was interrupted after {result.photons} photons; the figures "
                  f"and their error bars are those of the photons traced.") if result.partial else None
    with file_set(out, incomplete=incomplete) as stage:
        write_json(stage / JSON_NAME, content)
        write_csv(stage / CSV_NAME, result, objects)
        for name, object_name, _ in objects if charts else ():
            write_chart(stage / files[name], result, name, object_name)
    return {"json": out / JSON_NAME, "csv": out / CSV_NAME,
            "charts": {name: out / files[name] for name, _, _ in objects} if charts else {}}
