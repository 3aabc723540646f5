"""Report files of a trace: ``results.json``, ``results.csv`` and one spectrum chart per object.

bpy-free: the caller (``python -m greenflux run``, the demo, a script) passes a :class:`TraceResult`
and its results document (core.results.result_document), which ``results.json`` is, word for word;
the document's objects are the ones reported, by result name (the key the trace used: an
instance's name differs from its object's). Powers are W per bucket, chart values W/nm (bucket
power / bucket width).
"""

from __future__ import annotations

import csv
import hashlib
import json
import re
from pathlib import Path

import numpy as np

from .file_set import file_set

JSON_NAME, CSV_NAME = "results.json", "results.csv"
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


def write_reports(out_dir, result, document: dict) -> dict:
    """Write ``document`` (the results document of ``result``, core.results.result_document) as
    ``results.json``, with ``results.csv`` and the chart PNG of every object whose entry names
    one, into ``out_dir`` (created if needed) as one set (core.results.file_set: a failure or an
    interrupt leaves the previous set; partial results are committed with ``INCOMPLETE.txt``
    saying so). Returns ``{"json": path, "csv": path, "charts": {name: path}}``, the paths in
    ``out_dir``."""
    out = Path(out_dir)
    objects = [(name, entry["object_name"], entry["is_instance"]) for name, entry in document["objects"].items()]
    files = {name: entry["chart"] for name, entry in document["objects"].items() if entry.get("chart")}
    incomplete = (f"Partial results: the trace was interrupted after {result.photons} photons; the figures "
                  f"and their error bars are those of the photons traced.") if result.partial else None
    with file_set(out, incomplete=incomplete) as stage:
        write_json(stage / JSON_NAME, document)
        write_csv(stage / CSV_NAME, result, objects)
        for name, object_name, _ in objects:
            if name in files:
                write_chart(stage / files[name], result, name, object_name)
    return {"json": out / JSON_NAME, "csv": out / CSV_NAME, "charts": {name: out / f for name, f in files.items()}}
