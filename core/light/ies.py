"""IES LM-63 photometric files: read the 1986, 1991, 1995, 2002 and 2019 variants, write LM-63-2002.

Layout (ANSI/IESNA LM-63-2002 and ANSI/IES LM-63-2019): an optional version line
(``IESNA91``, ``IESNA:LM-63-1995``, ``IESNA:LM-63-2002``, ``IES:LM-63-2019``; none for 1986),
label lines (``[KEYWORD] text``, ``[MORE]`` continuing the previous keyword; free text in 1986
files, kept under ``LABEL``), a ``TILT=`` line (NONE, INCLUDE or a file in the .ies file's folder or
below it; any other file, by ``..``, an absolute path or a symlink, is refused unread), then
numbers separated by blanks, commas or line breaks: the tilt records if INCLUDE, ten numbers
(lamps, lumens per lamp, candela multiplier, vertical and horizontal angle counts, photometric
type, units, width, length, height), three (ballast factor, a field that is the ballast-lamp
photometric factor in 1986/1991, future use in 1995/2002 and the file generation type in 2019,
input watts), the vertical angles, the horizontal angles and one candela row per horizontal angle.

Absolute candela = file value × candela multiplier × ballast factor × (1986/1991: ballast-lamp
photometric factor) × the TILT multiplier at ``tilt_deg`` (default 0°, the lamp as measured).
``stated_lamp_flux_lm`` = lamps × lumens per lamp × candela multiplier (the rated lamp lumens on
the candela values' scale), None for absolute photometry (lumens per lamp = −1). LM-63 states no
luminaire flux or light output ratio, so ``stated_luminaire_flux_lm`` is None for IES files.

Type C data (the usual) are expanded by symmetry to 0-360 (:func:`.photometry.expand_c`).
Type B data (floodlights) are resampled onto a C-γ grid of ``type_b_step_deg`` (0.5° in C and γ
by default, plus a zero row at γ = 90.1°, see :func:`.photometry.pad_gamma`) by bilinear
interpolation in (H, V) at each node's direction, zero outside the measured range (which ends at
γ = 90: V = ±90 is horizontal for every H); ``measured`` keeps the file's own angles. Type B axes
in the luminaire frame: H = V = 0 is nadir (−z), H = 0, V = 90 is +x (photometric horizontal, as
for type C) and H increases clockwise seen from above (LM-63 definitions), so direction(H, V) =
(cos H sin V, −sin H, −cos H cos V). Type A files are refused.

Files (and texts) above :data:`MAX_PHOTOMETRIC_FILE_BYTES` are refused before they are read; the
EULUMDAT reader shares the limit.
"""

from __future__ import annotations

import datetime
import numbers
import re
from pathlib import Path

import numpy as np

from ..errors import InputError
from .photometry import (EDGE_STEP_DEG, LampSet, MeasuredGrid, Photometry, PhotometryFileError, bilinear,
                         c_symmetry, direction, expand_c, is_file, pad_gamma, read_source)

FOOT_M = 0.3048  # international foot, exact
MAX_PHOTOMETRIC_FILE_BYTES = 16 * 2 ** 20  # real IES and EULUMDAT files are below a few MB
_VERSION_LINES = {"IESNA91": 1991, "IESNA:LM-63-1991": 1991, "IESNA:LM-63-1995": 1995,
                  "IESNA:LM-63-2002": 2002, "IES:LM-63-2019": 2019}
_SPLIT = re.compile(r"[,\s]+")
_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_TILT_LINE = re.compile(r"\s*TILT\s*=\s*(.*?)\s*$", re.I)
_KEYWORD_LINE = re.compile(r"\s*\[([^\]]*)\]\s*(.*?)\s*$")
# Luminous opening shapes by the signs of (width, length, height) (LM-63-2002's table; earlier
# versions as Radiance's ies2rad reads them). A pair: circular if the negative sizes are equal.
_SHAPES_2002 = {"000": "point", "++0": "rectangle", "+++": "rectangle with luminous sides",
                "--0": ("circle", "ellipse"), "--+": ("vertical cylinder", "vertical elliptical cylinder"),
                "---": ("sphere", "ellipsoidal spheroid"),
                "-+-": ("horizontal cylinder along photometric horizontal",
                        "horizontal elliptical cylinder along photometric horizontal"),
                "+--": ("horizontal cylinder perpendicular to photometric horizontal",
                        "horizontal elliptical cylinder perpendicular to photometric horizontal"),
                "-0-": ("vertical circle facing photometric horizontal",
                        "vertical ellipse facing photometric horizontal")}
_SHAPES_2002["0--"] = _SHAPES_2002["-0-"]  # ies2rad reads the vertical circle with length, not width, negative
_SHAPES_1986 = {"000": "point", "++0": "rectangle", "+++": "rectangle with luminous sides", "-00": "circle",
                "-0+": "vertical cylinder", "-+0": "ellipse", "-++": "ellipsoid"}
_SHAPES_1995 = {"000": "point", "++0": "rectangle", "+++": "rectangle with luminous sides", "-00": "circle",
                "-0+": "vertical cylinder", "-0-": "sphere", "0+-": "horizontal cylinder along photometric horizontal",
                "+0-": "horizontal cylinder perpendicular to photometric horizontal",
                "+-+": "vertical elliptical cylinder", "-++": "vertical elliptical cylinder",
                "+--": "ellipsoid", "-+-": "ellipsoid"}


def _quote(text, limit=60):
    """``text`` for an error message: its repr (printable), cut after ``limit`` characters."""
    shown = repr(text)
    return shown if len(shown) <= limit else shown[:limit] + "..."


def read_photometric_source(path_or_text, kind: str):
    """:func:`.photometry.read_source`, after refusing a file of more than
    :data:`MAX_PHOTOMETRIC_FILE_BYTES` (or a text of more characters) unread: a bound on the
    time and memory one photometric file can take. Shared by the IES and EULUMDAT readers."""
    if isinstance(path_or_text, str) and ("\n" in path_or_text or "\r" in path_or_text):
        label, size, unit = f"{kind} text", len(path_or_text), "characters"
    elif isinstance(path_or_text, (str, Path)) and is_file(path_or_text):
        name, unit = str(path_or_text), "bytes"
        label = repr(name) if len(name) <= 300 else repr(name[:300] + "...")  # as read_source labels it
        try:
            size = Path(path_or_text).stat().st_size
        except OSError:
            size = 0  # read_source says why it cannot be read
    else:
        return read_source(path_or_text, kind)  # not a file: read_source names the problem
    if size > MAX_PHOTOMETRIC_FILE_BYTES:
        raise PhotometryFileError(label, None, f"{size:,} {unit}, more than the limit of "
                                               f"{MAX_PHOTOMETRIC_FILE_BYTES:,} {unit} for a photometric file "
                                               "(real IES and EULUMDAT files are below a few MB)")
    return read_source(path_or_text, kind)


class _Numbers:
    """The numbers of a file after its TILT line, each with its line number, read in order."""

    def __init__(self, label, lines, first_line):
        self.label = label
        self.items = [(tok, n) for n, line in enumerate(lines, start=first_line) for tok in _SPLIT.split(line) if tok]
        self.pos = 0
        self.end_line = max(first_line + len(lines) - 1, 1)

    def error(self, line, message):
        return PhotometryFileError(self.label, line, message)

    def take(self, n, what):
        """(values, line of each value) of the next ``n`` numbers, called ``what`` in errors."""
        left = len(self.items) - self.pos
        if n > left:
            line = self.items[self.pos][1] if left else self.end_line
            raise self.error(line, f"expected {n} {what}, found {left} numbers before end of file")
        chunk = self.items[self.pos:self.pos + n]
        self.pos += n
        values = np.empty(n)
        for k, (tok, line) in enumerate(chunk):
            if not _NUMBER.fullmatch(tok):
                raise self.error(line, f"expected a number ({what}{'' if n == 1 else f', {k + 1} of {n}'}), "
                                       f"found {tok[:40]!r}")
            values[k] = float(tok)
            if not np.isfinite(values[k]):
                raise self.error(line, f"expected a finite number ({what}), found {tok[:40]!r}")
        return values, np.array([line for _, line in chunk], dtype=np.int64)

    def one(self, what, check=None, expected=""):
        """The next number; ``check(value)`` false raises 'expected <expected>'."""
        (value,), (line,) = self.take(1, what)
        if check is not None and not check(value):
            raise self.error(line, f"expected {what} {expected}, found {value:g}")
        return float(value), int(line)

    def integer(self, what, check=None, expected=""):
        value, line = self.one(what)
        if not value.is_integer():
            raise self.error(line, f"expected a whole number ({what}), found {value:g}")
        if check is not None and not check(value):
            raise self.error(line, f"expected {what} {expected}, found {value:g}")
        return int(value), line

    def expect_end(self, after):
        if self.pos < len(self.items):
            tok, line = self.items[self.pos]
            raise self.error(line, f"expected end of file after {after}, found {tok[:40]!r}")


def _label_lines(label, lines):
    """(version year, keywords, TILT value, index of the TILT line)."""
    first = lines[0].strip() if lines else ""
    year, start = _VERSION_LINES.get(first.upper().replace(" ", ""), 1986), 1
    if year == 1986:
        start = 0
        if re.match(r"IES(NA)?\s*:", first, re.I):
            raise PhotometryFileError(label, 1, "expected a version line IESNA91, IESNA:LM-63-1995, "
                                                f"IESNA:LM-63-2002 or IES:LM-63-2019, found {first[:60]!r}")
    parts, last = {}, None  # each keyword's lines, joined once at the end: linear in the file's length
    for i in range(start, len(lines)):
        tilt = _TILT_LINE.match(lines[i])
        if tilt:
            return year, {key: "\n".join(texts) for key, texts in parts.items()}, tilt.group(1), i
        m = _KEYWORD_LINE.match(lines[i])
        key, text = (m.group(1).strip().upper(), m.group(2)) if m else ("LABEL", lines[i].strip())
        if key == "MORE" and last is not None:
            key = last
        parts.setdefault(key, []).append(text)
        last = key
    raise PhotometryFileError(label, max(len(lines), 1), "expected a 'TILT=' line after the label lines, "
                                                         "found end of file")


def _tilt(label, folder, spec, line, nums):
    """Tilt table (geometry, angles_deg, factors) or None, from the file (INCLUDE) or a tilt file."""
    if spec.upper() == "NONE":
        return None
    if spec.upper() != "INCLUDE":
        if folder is None:
            raise PhotometryFileError(label, line, f"TILT={_quote(spec)} names a tilt file; read the IES file from "
                                                   "its path so that the file next to it can be found")
        path = _tilt_path(label, folder, spec, line)
        if not is_file(path):
            raise PhotometryFileError(label, line, f"expected the tilt file {_quote(spec)} next to the IES file, "
                                                   f"found no file {_quote(str(path), 300)}")
        tilt_label, text, _ = read_photometric_source(path, "IES tilt")
        nums = _Numbers(tilt_label, text.splitlines(), 1)
    geometry, _ = nums.integer("lamp-to-luminaire geometry", lambda g: g in (1, 2, 3), "1, 2 or 3")
    n, _ = nums.integer("number of tilt angles", lambda k: k >= 1, ">= 1")
    angles, lines = nums.take(n, "tilt angles")
    bad = np.flatnonzero(np.diff(angles) <= 0) + 1
    if bad.size or angles[0] < 0 or angles[-1] > 180:
        k = bad[0] if bad.size else 0
        raise nums.error(lines[k], f"expected ascending tilt angles within 0..180 degrees, found {angles[k]:g}")
    factors, lines = nums.take(n, "tilt multiplying factors")
    if np.any(factors < 0):
        k = np.flatnonzero(factors < 0)[0]
        raise nums.error(lines[k], f"expected tilt multiplying factors >= 0, found {factors[k]:g}")
    if spec.upper() != "INCLUDE":
        nums.expect_end("the tilt table")
    return geometry, angles, factors


def _tilt_path(label, folder, spec, line):
    """The tilt file ``spec`` names, resolved (``..`` and symlinks followed); it must lie in the IES
    file's folder or below it, so that an IES file cannot have any other file read (issue 12)."""
    base = Path(folder).resolve()
    try:
        path = (base / spec).resolve()
    except (OSError, ValueError, RuntimeError):  # a NUL in the name, a symlink loop
        raise PhotometryFileError(label, line, f"TILT={_quote(spec)} is not a usable file name") from None
    if not path.is_relative_to(base):
        raise PhotometryFileError(label, line, f"TILT={_quote(spec)} names a file outside the folder of the IES "
                                               "file; a tilt file must lie in that folder or below it")
    return path


def _opening_shape(year, width, length, height):
    sign = "".join("-" if x < 0 else "0" if x == 0 else "+" for x in (width, length, height))
    table = _SHAPES_2002 if year >= 2002 else _SHAPES_1995 if year == 1995 else _SHAPES_1986
    shape = table.get(sign, "vertical rectangle" if sign in ("0++", "+0+") else f"unrecognised (signs {sign})")
    if isinstance(shape, tuple):
        negative = [abs(x) for x in (width, length, height) if x < 0]
        shape = shape[0] if np.allclose(negative, negative[0], rtol=1e-6) else shape[1]
    return shape


def type_b_to_c(h_deg, v_deg, table, step_deg=0.5):
    """(c_deg, gamma_deg, candela) on a type C grid of ``step_deg`` from type B data (module docstring).

    ``table[i, j]`` at (H_i, V_j); H and V each run −90..90, or 0..90 for data symmetric in them."""
    n_c, n_g = int(np.ceil(360.0 / step_deg - 1e-9)), int(np.ceil(180.0 / step_deg - 1e-9))
    c = np.linspace(0.0, 360.0, n_c + 1)
    # V = ±90 is γ = 90 for every H: a zero row just past it keeps the edge sharp (pad_gamma)
    g = np.union1d(np.linspace(0.0, 180.0, n_g + 1), [90.0 + min(step_deg, EDGE_STEP_DEG)])
    d = direction(*np.meshgrid(c, g, indexing="ij"))
    h = np.degrees(np.arcsin(np.clip(-d[..., 1], -1.0, 1.0)))
    v = np.degrees(np.arctan2(d[..., 0], -d[..., 2]))
    h, v = (np.abs(x) if axis[0] == 0.0 else x for x, axis in ((h, h_deg), (v, v_deg)))
    eps = 1e-9
    inside = (h >= h_deg[0] - eps) & (h <= h_deg[-1] + eps) & (v >= v_deg[0] - eps) & (v <= v_deg[-1] + eps)
    cd = np.where(inside, bilinear(h_deg, v_deg, table, h, v), 0.0)
    cd[-1] = cd[0]  # C = 360 is the C = 0 half-plane
    return c, g, cd


def read_ies(path_or_text, *, tilt_deg=0.0, type_b_step_deg=0.5, name=None) -> Photometry:
    """Read an IES LM-63 file (a path, or the file's text) into a :class:`Photometry`.

    ``tilt_deg``: the luminaire's installed tilt for a TILT table (degrees, within the table).
    ``type_b_step_deg``: C and γ step of the grid type B data are resampled onto. Any malformed
    content raises :class:`PhotometryFileError` naming the file, the line, what was expected
    and what was found; nothing is returned half-read."""
    label, text, folder = read_photometric_source(path_or_text, "IES")
    if not (isinstance(tilt_deg, numbers.Real) and np.isfinite(tilt_deg)):
        raise InputError(f"{label}: tilt_deg must be a finite number of degrees, got {tilt_deg!r}")
    if not (isinstance(type_b_step_deg, numbers.Real) and 0.01 <= type_b_step_deg <= 15.0):
        raise InputError(f"{label}: type_b_step_deg must be within 0.01..15 degrees, got {type_b_step_deg!r}")
    lines = text.splitlines()
    year, keywords, tilt_spec, tilt_index = _label_lines(label, lines)
    nums = _Numbers(label, lines[tilt_index + 1:], tilt_index + 2)
    tilt = _tilt(label, folder, tilt_spec, tilt_index + 1, nums)
    n_lamps, _ = nums.integer("number of lamps", lambda n: n >= 1, ">= 1")
    lumens, _ = nums.one("lumens per lamp", lambda x: x > 0 or x == -1, "> 0, or -1 for absolute photometry")
    multiplier, _ = nums.one("candela multiplier", lambda x: x > 0, "> 0")
    n_v, _ = nums.integer("number of vertical angles", lambda n: n >= 2, ">= 2")
    n_h, _ = nums.integer("number of horizontal angles", lambda n: n >= 1, ">= 1")
    ptype, ptype_line = nums.integer("photometric type", lambda t: t in (1, 2, 3), "1 (C), 2 (B) or 3 (A)")
    if ptype == 3:
        raise nums.error(ptype_line, "photometric type A (3) is not supported; expected type C (1) or B (2)")
    units, _ = nums.integer("units type", lambda u: u in (1, 2), "1 (feet) or 2 (metres)")
    width, _ = nums.one("luminous opening width")
    length, _ = nums.one("luminous opening length")
    height, _ = nums.one("luminous opening height")
    ballast, _ = nums.one("ballast factor", lambda x: x > 0, "> 0")
    check = (lambda x: x > 0) if year < 1995 else None
    field2, _ = nums.one("ballast-lamp photometric factor" if year < 1995 else "future use / file generation type",
                         check, "> 0")
    watts, _ = nums.one("input watts", lambda x: x >= 0, ">= 0")
    v, v_lines = nums.take(n_v, "vertical angles")
    h, h_lines = nums.take(n_h, "horizontal angles")
    cd, cd_lines = nums.take(n_v * n_h, f"candela values ({n_h} horizontal × {n_v} vertical angles)")
    nums.expect_end(f"the {n_h * n_v} candela values")
    for what, a, a_lines in (("vertical", v, v_lines), ("horizontal", h, h_lines)):
        bad = np.flatnonzero(np.diff(a) <= 0)
        if bad.size:
            k = bad[0] + 1
            raise nums.error(a_lines[k], f"expected ascending {what} angles, found {a[k]:g} after {a[k - 1]:g}")
    bad = np.flatnonzero(cd < 0)
    if bad.size:
        k = bad[0]
        raise nums.error(cd_lines[k], f"expected candela values >= 0, found {cd[k]:g} (horizontal angle "
                                      f"{h[k // n_v]:g}, vertical angle {v[k % n_v]:g})")
    factor = multiplier * ballast * (field2 if year < 1995 else 1.0)
    tilt_fields = None
    if tilt is not None:
        geometry, t_angles, t_factors = tilt
        if not t_angles[0] <= tilt_deg <= t_angles[-1]:
            raise InputError(f"{label}: tilt_deg={tilt_deg:g} is outside the file's tilt table "
                             f"({t_angles[0]:g}..{t_angles[-1]:g} degrees)")
        tilt_factor = float(np.interp(tilt_deg, t_angles, t_factors))
        factor *= tilt_factor
        tilt_fields = {"lamp_to_luminaire_geometry": geometry, "angles_deg": tuple(t_angles),
                       "multiplying_factors": tuple(t_factors), "tilt_deg": float(tilt_deg), "factor": tilt_factor}
    with np.errstate(over="ignore", invalid="ignore"):
        table = cd.reshape(n_h, n_v) * factor
    if not np.all(np.isfinite(table)):
        raise nums.error(cd_lines[0], "expected candela values that stay finite once multiplied by the "
                                      f"multipliers ({factor:g}), found an overflow")
    if ptype == 1:
        try:
            c_symmetry(h)
        except ValueError as exc:
            raise nums.error(h_lines[0], str(exc)) from None
        try:
            g_full, full = pad_gamma(v, table)
        except ValueError as exc:
            raise nums.error(v_lines[0], str(exc)) from None
        c_full, full = expand_c(h, full)
    else:
        for what, a, a_lines in (("horizontal", h, h_lines), ("vertical", v, v_lines)):
            if a.size < 2 or a[0] not in (-90.0, 0.0) or a[-1] != 90.0:
                raise nums.error(a_lines[0], f"expected type B {what} angles from -90 (or 0 if symmetric) to 90, "
                                             f"found {a.size} angle(s) from {a[0]:g} to {a[-1]:g}")
        c_full, g_full, full = type_b_to_c(h, v, table, type_b_step_deg)
    unit_m = FOOT_M if units == 1 else 1.0
    absolute = lumens == -1
    fields = {"version_year": year, "photometric_type": "CBA"[ptype - 1], "units": ("feet", "metres")[units - 1],
              "number_of_lamps": n_lamps, "lumens_per_lamp": lumens, "candela_multiplier": multiplier,
              "ballast_factor": ballast, "input_watts": watts, "absolute_photometry": absolute, "tilt": tilt_fields,
              {1986: "ballast_lamp_photometric_factor", 1991: "ballast_lamp_photometric_factor",
               2019: "file_generation_type"}.get(year, "future_use"): field2}
    default_name = Path(path_or_text).stem if folder is not None else "IES photometry"
    lamp_set = LampSet(n_lamps, keywords.get("LAMP", ""), None if absolute else n_lamps * lumens, "", "", watts)
    try:
        return Photometry(
            c_full, g_full, full, format=f"IES LM-63-{year}", source_path=None if folder is None else str(path_or_text),
            name=name or keywords.get("LUMINAIRE") or keywords.get("LUMCAT") or keywords.get("TEST") or default_name,
            keywords=keywords, stated_lamp_flux_lm=None if absolute else n_lamps * lumens * multiplier,
            stated_luminaire_flux_lm=None,
            luminous_opening_m=(abs(width) * unit_m, abs(length) * unit_m, abs(height) * unit_m),
            luminous_opening_shape=_opening_shape(year, width, length, height), input_power_w=watts,
            lamp_sets=(lamp_set,),
            measured=MeasuredGrid("CB"[ptype - 1], h, v, table), file_fields=fields)
    except InputError as exc:
        raise PhotometryFileError(label, None, str(exc)) from None


def _encode_opening(photometry):
    w, l, h = photometry.luminous_opening_m
    d = max(w, l)
    return {"point": (0.0, 0.0, 0.0), "rectangle": (w, l, 0.0), "circle": (-d, -d, 0.0),
            "vertical cylinder": (-d, -d, h), "sphere": (-d, -d, -d)}.get(photometry.luminous_opening_shape, (w, l, h))


def _wrap(values, digits, per_line=10):
    text = [f"{x:.{digits}g}" for x in values]
    return [" ".join(text[i:i + per_line]) for i in range(0, len(text), per_line)]


def write_ies(path, photometry: Photometry, keywords=None, *, digits=10) -> None:
    """Write ``photometry`` as an IES LM-63-2002 file (type C, metres, TILT=NONE, full 0-360 × 0-180
    grid, ``digits`` significant digits).

    Keywords: [TEST], [TESTLAB], [ISSUEDATE], [MANUFAC] (required by LM-63-2002; placeholders when
    missing), [LUMINAIRE] = the name, then the photometry's keywords and ``keywords`` (names without
    brackets; line breaks become [MORE] lines). Lumens per lamp = ``stated_lamp_flux_lm`` with one
    lamp, or −1 (absolute photometry) when there is none; the multipliers are 1."""
    kw = {"TEST": "GreenFlux export", "TESTLAB": "none", "ISSUEDATE": datetime.date.today().isoformat(),
          "MANUFAC": "unknown", "LUMINAIRE": photometry.name}
    kw.update({k: v for k, v in photometry.keywords.items() if k != "LABEL"})
    kw.update(keywords or {})
    lines = ["IESNA:LM-63-2002"]
    for key, value in kw.items():
        if not re.fullmatch(r"_?[A-Z0-9_]+", str(key)) or key == "MORE":
            raise InputError(f"IES keyword {key!r} must be upper-case letters, digits and '_' (without brackets)")
        first, *more = str(value).splitlines() or [""]
        lines += [f"[{key}] {first}".rstrip()] + [f"[MORE] {m}".rstrip() for m in more]
    lumens = photometry.stated_lamp_flux_lm
    w, l, h = _encode_opening(photometry)
    c, g = photometry.c_angles_deg, photometry.gamma_angles_deg
    lines += ["TILT=NONE",
              f"1 {-1 if lumens is None else float(lumens):.{digits}g} 1 {g.size} {c.size} 1 2 "
              f"{w:.{digits}g} {l:.{digits}g} {h:.{digits}g}",
              f"1 1 {float(photometry.input_power_w or 0.0):.{digits}g}"]
    lines += _wrap(g, digits) + _wrap(c, digits)
    for row in photometry.candela_table:
        lines += _wrap(row, digits)
    Path(path).write_text("\r\n".join(lines) + "\r\n", encoding="utf-8")
