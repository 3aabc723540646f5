"""EULUMDAT (.ldt) photometric files (A. Stockmar, EULUMDAT format, Light Consult Inc., Berlin, 1990).

One field a line: company; Ityp (0-3); Isym (0-4); Mc C planes over 0-360 and their spacing
Dc; Ng intensities per plane and their spacing Dg; report number, luminaire name, luminaire
number, file name, date/user; luminaire length/diameter, width (0: circular), height and the
luminous area's length/diameter, width and heights in the C0, C90, C180, C270 planes (mm);
downward flux fraction DFF (%); light output ratio LORL (%); conversion factor for the
intensities; tilt during measurement (°); the number n of lamp sets, then n lines each of the
number of lamps, lamp type, total lamp flux (lm), colour temperature, colour rendering and
wattage with ballast (W); ten direct ratios (room indices 0.6 to 5); the Mc C angles; the Ng
γ angles; the intensities (cd/klm) of the stored planes, Ng per plane.

Stored planes by Isym: 0 all Mc; 1 one (rotational symmetry about the vertical axis); 2 C0-C180
(Mc/2 + 1; symmetric to the C0-C180 plane); 3 planes Mc1 = 3Mc/4 + 1 to Mc1 + Mc/2 counted
round the circle, i.e. C270 … C360/C0 … C90 (symmetric to the C90-C270 plane); 4 C0-C90
(Mc/4 + 1; symmetric to both planes).

Absolute candela = intensity (cd/klm) × Φ1 / 1000 lm × conversion factor, Φ1 the total flux of
the first lamp set (the set the intensities were measured with; further sets are alternatives
kept in ``lamp_sets``). A negative number of lamps marks absolute photometry: Φ1 is then the
luminaire's own flux and ``stated_lamp_flux_lm`` is None. ``stated_luminaire_flux_lm`` = Φ1 ×
LORL / 100, which a consistent file's zonal flux reproduces. Sizes in mm become metres.

A file above :data:`.ies.MAX_PHOTOMETRIC_FILE_BYTES` is refused before it is read; the file name
field is kept as text and never opened.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..errors import InputError
from .ies import read_photometric_source
from .photometry import LampSet, MeasuredGrid, Photometry, PhotometryFileError, expand_c, pad_gamma

_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")


class _Lines:
    """The file's lines, read one field at a time; errors name the file and the 1-based line."""

    def __init__(self, label, text):
        self.label = label
        self.lines = text.splitlines()
        while self.lines and not self.lines[-1].strip():
            self.lines.pop()
        self.pos = 0

    def error(self, line, message):
        return PhotometryFileError(self.label, line, message)

    def text(self, what):
        if self.pos >= len(self.lines):
            raise self.error(self.pos + 1, f"expected {what}, found end of file")
        self.pos += 1
        return self.lines[self.pos - 1].strip()

    def block(self, n, what):
        """(values, first line) of ``n`` numbers, one a line."""
        left = len(self.lines) - self.pos
        if n > left:
            raise self.error(self.pos + 1, f"expected {what}, found end of file" if n == 1 else
                             f"expected {n} {what}, one a line, found {left} lines before end of file")
        values = np.empty(n)
        for k in range(n):
            field = self.lines[self.pos + k].strip()
            if not _NUMBER.fullmatch(field):
                which = what if n == 1 else f"{what}, {k + 1} of {n}"
                found = repr(field[:40]) if field else "an empty line"
                raise self.error(self.pos + k + 1, f"expected a number ({which}), found {found}")
            values[k] = float(field)
            if not np.isfinite(values[k]):
                raise self.error(self.pos + k + 1, f"expected a finite number ({what}), found {field[:40]!r}")
        self.pos += n
        return values, self.pos - n + 1

    def number(self, what, check=None, expected=""):
        (value,), line = self.block(1, what)
        if check is not None and not check(value):
            raise self.error(line, f"expected {what} {expected}, found {value:g}")
        return float(value)

    def integer(self, what, check=None, expected=""):
        value = self.number(what)
        if not value.is_integer() or (check is not None and not check(value)):
            raise self.error(self.pos, f"expected {what} {expected or 'as a whole number'}, found {value:g}")
        return int(value)


def _stored_planes(f, isym, mc, c, c_line):
    """Indices of the stored C planes among the Mc listed angles, checking the symmetry's angles."""
    quarter = {2: 2, 3: 4, 4: 4}.get(isym, 1)
    if mc % quarter:
        raise f.error(4, f"expected a number of C planes Mc divisible by {quarter} for symmetry indicator {isym}, "
                         f"found {mc}")
    index = {0: list(range(mc)), 1: [0], 2: list(range(mc // 2 + 1)), 4: list(range(mc // 4 + 1)),
             3: [(3 * mc // 4 + k) % mc for k in range(mc // 2 + 1)]}[isym]
    must = {2: [(mc // 2, 180.0)], 3: [(3 * mc // 4, 270.0), (mc // 4, 90.0)], 4: [(mc // 4, 90.0)]}.get(isym, [])
    for k, angle in must:
        if c[k] != angle:
            raise f.error(c_line + k, f"expected C angle {angle:g} (C plane {k + 1} of {mc}) for symmetry "
                                      f"indicator {isym}, found {c[k]:g}")
    return index


def read_eulumdat(path_or_text, *, name=None) -> Photometry:
    """Read a EULUMDAT file (a path, or the file's text) into a :class:`Photometry`.

    Any malformed content raises :class:`PhotometryFileError` naming the file, the line, what was
    expected and what was found; nothing is returned half-read."""
    label, text, folder = read_photometric_source(path_or_text, "EULUMDAT")
    f = _Lines(label, text)
    company = f.text("the company identification")
    ityp = f.integer("type indicator Ityp", lambda x: 0 <= x <= 3, "0, 1, 2 or 3")
    isym = f.integer("symmetry indicator Isym", lambda x: 0 <= x <= 4, "0, 1, 2, 3 or 4")
    mc = f.integer("number of C planes Mc", lambda x: x >= 1, ">= 1")
    dc = f.number("C plane distance Dc", lambda x: 0 <= x <= 360, "within 0..360 degrees")
    ng = f.integer("number of intensities per plane Ng", lambda x: x >= 2, ">= 2")
    dg = f.number("intensity distance Dg", lambda x: 0 <= x <= 180, "within 0..180 degrees")
    report, luminaire, number, file_name, date_user = (f.text(w) for w in (
        "the measurement report number", "the luminaire name", "the luminaire number", "the file name",
        "the date/user"))
    sizes_mm, _ = f.block(9, "luminaire and luminous area sizes (mm)")
    if np.any(sizes_mm < 0):
        k = int(np.flatnonzero(sizes_mm < 0)[0])
        raise f.error(13 + k, f"expected a size >= 0 mm, found {sizes_mm[k]:g}")
    dff = f.number("downward flux fraction DFF (%)", lambda x: 0 <= x <= 100, "within 0..100")
    lorl = f.number("light output ratio LORL (%)", lambda x: 0 < x <= 100, "within 0 (excluded)..100")
    conversion = f.number("conversion factor for intensities", lambda x: x > 0, "> 0")
    tilt = f.number("tilt of the luminaire during measurement (degrees)")
    n_sets = f.integer("number of lamp sets", lambda x: x >= 1, ">= 1")
    if 6 * n_sets > len(f.lines) - f.pos:
        raise f.error(f.pos + 1, f"expected {6 * n_sets} lines for {n_sets} lamp sets, found "
                                 f"{len(f.lines) - f.pos} lines before end of file")
    counts = [f.integer(f"number of lamps (set {k + 1})", lambda x: x != 0, "other than 0") for k in range(n_sets)]
    types = [f.text(f"the lamp type (set {k + 1})") for k in range(n_sets)]
    fluxes = [f.number(f"total lamp flux in lm (set {k + 1})", lambda x: x > 0, "> 0") for k in range(n_sets)]
    colours = [f.text(f"the colour temperature (set {k + 1})") for k in range(n_sets)]
    renderings = [f.text(f"the colour rendering (set {k + 1})") for k in range(n_sets)]
    watts = [f.number(f"wattage in W (set {k + 1})", lambda x: x >= 0, ">= 0") for k in range(n_sets)]
    direct_ratios, _ = f.block(10, "direct ratios")
    c, c_line = f.block(mc, "C angles")
    g, g_line = f.block(ng, "γ angles")
    for what, a, first in (("C", c, c_line), ("γ", g, g_line)):
        bad = np.flatnonzero(np.diff(a) <= 0)
        if bad.size:
            k = bad[0] + 1
            raise f.error(first + k, f"expected ascending {what} angles, found {a[k]:g} after {a[k - 1]:g}")
    if c[0] != 0.0 or c[-1] >= 360.0:
        raise f.error(c_line, f"expected C angles from 0 to below 360 degrees, found {c[0]:g} to {c[-1]:g}")
    index = _stored_planes(f, isym, mc, c, c_line)
    cd_klm, cd_line = f.block(len(index) * ng, f"intensities in cd/klm ({len(index)} C planes × {ng} γ angles)")
    if f.pos < len(f.lines):
        raise f.error(f.pos + 1, f"expected end of file after the intensities, found {f.lines[f.pos].strip()[:40]!r}")
    if np.any(cd_klm < 0):
        k = int(np.flatnonzero(cd_klm < 0)[0])
        raise f.error(cd_line + k, f"expected intensities >= 0 cd/klm, found {cd_klm[k]:g}")
    with np.errstate(over="ignore", invalid="ignore"):
        stored = cd_klm.reshape(len(index), ng) * (fluxes[0] / 1000.0 * conversion)
    if not np.all(np.isfinite(stored)):
        raise f.error(cd_line, "expected intensities that stay finite in candela, found an overflow")
    angles = c[index]
    try:
        g_full, table = pad_gamma(g, stored)
    except ValueError as exc:
        raise f.error(g_line, str(exc)) from None
    if isym == 0:
        c_full, table = expand_c(np.append(angles, 360.0), np.vstack([table, table[:1]]))
    elif isym == 1:
        c_full, table = expand_c([0.0], table)
    elif isym == 3:  # the row stored at C lies at 180 - C by the symmetry: 90..270 ascending
        c_full, table = expand_c(((180.0 - angles) % 360.0)[::-1], table[::-1])
    else:
        c_full, table = expand_c(angles, table)
    absolute = counts[0] < 0
    length, width, height, area_length, area_width = (x / 1000.0 for x in sizes_mm[:5])
    area_heights = tuple(x / 1000.0 for x in sizes_mm[5:])
    area_height = max(area_heights)
    if area_length == 0 and area_width == 0:
        shape = "point"
    elif area_width == 0:
        shape = "circle" if area_height == 0 else "vertical cylinder"
    else:
        shape = "rectangle" if area_height == 0 else "rectangle with luminous sides"
    keywords = {k: v for k, v in (("MANUFAC", company), ("TEST", report), ("LUMINAIRE", luminaire),
                                  ("LUMCAT", number), ("ISSUEDATE", date_user), ("LAMP", types[0])) if v}
    fields = {"type_indicator": ityp, "symmetry_indicator": isym, "mc": mc, "dc_deg": dc, "ng": ng, "dg_deg": dg,
              "report_number": report, "luminaire_number": number, "file_name": file_name, "date_user": date_user,
              "dff_percent": dff, "lorl_percent": lorl, "conversion_factor": conversion,
              "measurement_tilt_deg": tilt, "direct_ratios": tuple(direct_ratios), "absolute_photometry": absolute,
              "luminous_area_heights_m": area_heights}
    try:
        return Photometry(
            c_full, g_full, table, format="EULUMDAT", source_path=None if folder is None else str(path_or_text),
            name=name or luminaire or (Path(path_or_text).stem if folder is not None else "EULUMDAT photometry"),
            keywords=keywords, stated_lamp_flux_lm=None if absolute else fluxes[0],
            stated_luminaire_flux_lm=fluxes[0] * lorl / 100.0,
            luminous_opening_m=(area_width or area_length, area_length, area_height), luminous_opening_shape=shape,
            luminaire_size_m=(width or length, length, height), input_power_w=watts[0],
            lamp_sets=tuple(LampSet(*s) for s in zip(counts, types, fluxes, colours, renderings, watts)),
            measured=MeasuredGrid("C", angles, g, stored), file_fields=fields)
    except InputError as exc:
        raise PhotometryFileError(label, None, str(exc)) from None
