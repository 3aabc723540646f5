"""The results table of a sweep: one row per case, as CSV (every digit) and Markdown (to read).

Per sensor (area-weighted over its cells, exact batch-means errors): mean PPFD ± 1σ (µmol m⁻²
s⁻¹, 400-700 nm), uniformity min/avg of the cells' PPFD (cell noise lowers it at small photon
counts), YPF (µmol m⁻² s⁻¹, McCree 1972 RQE) and R:FR (655-665 / 725-735 nm photons, Smith
1982). For the plants (objects matching the sweep's ``plants`` pattern): absorbed power (W) and
absorbed PAR photon flux (µmol/s), summed. Then photons traced and the case's seconds (scene
built and traced).
"""

from __future__ import annotations

import csv
import fnmatch
import math
from pathlib import Path

from ..results.file_set import file_set
from .sweep_file import Sweep, value_text

SENSOR_FIGURES = ("ppfd_umol_m2_s", "ppfd_stderr_umol_m2_s", "uniformity_min_avg", "ypf_umol_m2_s", "r_fr")
PLANT_FIGURES = ("plants_absorbed_w", "plants_absorbed_ppf_umol_s")
RUN_FIGURES = ("photons", "time_s", "error")


def case_figures(result, plants: str) -> dict:
    """The table's figures of one case's TraceResult; ``plants``: fnmatch pattern of object names."""
    row = {}
    for s in result.sensors:
        row[f"ppfd_umol_m2_s[{s}]"] = float(result.ppfd(s, per_face=False))
        row[f"ppfd_stderr_umol_m2_s[{s}]"] = float(result.ppfd_stderr(s, per_face=False))
        row[f"uniformity_min_avg[{s}]"] = float(result.uniformity(s)[0])
        row[f"ypf_umol_m2_s[{s}]"] = float(result.ypf(s, per_face=False))
        row[f"r_fr[{s}]"] = float(result.red_far_red(s, per_face=False))
    names = [n for n in result.objects if fnmatch.fnmatchcase(n, plants)]
    row["plants_absorbed_w"] = sum(result.total(n) for n in names)
    row["plants_absorbed_ppf_umol_s"] = sum(float(result.ppf_umol_s(n)) for n in names)
    row["photons"] = result.photons
    return row


def table_columns(sweep: Sweep, rows: list[dict]) -> list[str]:
    """case, the axes, each sensor's figures (sensors in order of first appearance), the rest."""
    sensors = []
    for row in rows:
        for key in row:
            if key.startswith("ppfd_umol_m2_s["):
                name = key[len("ppfd_umol_m2_s["):-1]
                if name not in sensors:
                    sensors.append(name)
    columns = ["case", *sweep.axes, *(f"{f}[{s}]" for s in sensors for f in SENSOR_FIGURES), *PLANT_FIGURES,
               "photons", "time_s"]
    if any(row.get("error") for row in rows):
        columns.append("error")
    return columns


def write_tables(sweep: Sweep, rows: list[dict], out_dir) -> tuple[Path, Path]:
    """``results.csv`` and ``results.md`` in ``out_dir`` (made if missing); ``rows`` hold
    "case" (1-based), the axes' values and :func:`case_figures`, "time_s" and, for a failed
    case, "error" with its message. Both are replaced as one set (core.results.file_set)."""
    out = Path(out_dir)
    rows = sorted(rows, key=lambda r: r["case"])
    columns = table_columns(sweep, rows)
    with file_set(out) as stage:
        with open(stage / "results.csv", "w", newline="", encoding="utf-8") as f:
            writer = csv.writer(f)
            writer.writerow(columns)
            for row in rows:
                writer.writerow([_csv_cell(row.get(c)) for c in columns])
        (stage / "results.md").write_text(markdown_table(sweep, rows, columns), encoding="utf-8")
    return out / "results.csv", out / "results.md"


def markdown_table(sweep: Sweep, rows: list[dict], columns: list[str]) -> str:
    """The table for reading: PPFD as mean ± 1σ, figures rounded, one column per axis."""
    sensors = [c[len("ppfd_umol_m2_s["):-1] for c in columns if c.startswith("ppfd_umol_m2_s[")]
    head = ["case", *sweep.axes]
    for s in sensors:
        head += [f"{s}: PPFD µmol m⁻² s⁻¹", f"{s}: U min/avg", f"{s}: YPF µmol m⁻² s⁻¹", f"{s}: R:FR"]
    head += ["plants absorbed W", "plants absorbed PPF µmol/s", "photons", "time s"]
    has_error = "error" in columns
    if has_error:
        head.append("error")
    lines = [f"# {sweep.name}", "",
             f"Scene builder `{sweep.builder}`"
             + (f" with {', '.join(f'{k}={value_text(v)}' for k, v in sweep.scene.items())}" if sweep.scene else "")
             + f"; trace settings: {', '.join(f'{k}={v}' for k, v in sweep.trace.items()) or 'defaults'}; "
             f"plants: objects matching `{sweep.plants}`. {len(rows)} cases.", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in rows:
        cells = [str(row["case"]), *(value_text(row.get(a, "")) for a in sweep.axes)]
        for s in sensors:
            ppfd, err = row.get(f"ppfd_umol_m2_s[{s}]"), row.get(f"ppfd_stderr_umol_m2_s[{s}]")
            cells += [f"{ppfd:.4g} ± {err:.2g}" if ppfd is not None else "",
                      _fmt(row.get(f"uniformity_min_avg[{s}]"), ".3f"), _fmt(row.get(f"ypf_umol_m2_s[{s}]"), ".4g"),
                      _fmt(row.get(f"r_fr[{s}]"), ".3g")]
        cells += [_fmt(row.get("plants_absorbed_w"), ".4g"), _fmt(row.get("plants_absorbed_ppf_umol_s"), ".4g"),
                  _fmt(row.get("photons"), ","), _fmt(row.get("time_s"), ".1f")]
        if has_error:
            cells.append(str(row.get("error") or "").replace("|", "\\|"))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _fmt(value, spec: str) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    return format(value, spec)


def _csv_cell(value):
    if value is None:
        return ""
    return value_text(value)
