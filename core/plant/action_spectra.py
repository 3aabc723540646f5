"""Plant action spectra: relative response against wavelength, read from the plant presets.

An :class:`ActionSpectrum` is a piecewise polynomial of degree <= 3 between its knots and zero
outside [first knot, last knot], so that band integrals against piecewise-linear spectra can be
done exactly (core.spectra.photon_integrals). Two spectra are used by the plant figures:

- McCree's (1972a) relative quantum efficiency of photosynthesis (RQE), tabulated every 25 nm from
  350 to 725 nm (``presets/plant/mccree1972a_rqe.csv``). Between the points it is interpolated with
  PCHIP (Fritsch & Carlson 1980, SIAM J. Numer. Anal. 17:238-246), a smooth (C1) cubic that keeps
  each interval monotone and never overshoots the data: it stays within 0..1 and keeps the peak
  at 625 nm at 1.00. A natural cubic spline (what photobiologyWavebands uses) overshoots to 1.008
  near 619 nm; the two differ by at most 0.031 (field) / 0.039 (chamber) in RQE and by 0.05 % in
  the integral. The response is zero below 350 nm and above 725 nm, where McCree tabulates none.
- Phytochrome photoconversion cross-sections of Pr and Pfr (sigma_R, sigma_FR), for the
  photostationary state. No table is shipped (see presets/plant/README.md); one supplied in the
  format ``wavelength_nm,sigma_r,sigma_fr`` is interpolated linearly between its rows.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..spectra.spectrum_io import data_lines

PLANT_PRESETS = Path(__file__).resolve().parents[2] / "presets" / "plant"
MCCREE_RQE_FILE = PLANT_PRESETS / "mccree1972a_rqe.csv"
SAGER_PHYTOCHROME_FILE = PLANT_PRESETS / "sager1988_phytochrome.csv"
MANCINELLI_PHYTOCHROME_FILE = PLANT_PRESETS / "mancinelli1994_phytochrome.csv"
MCCREE_COLUMNS = {"field": "field_mean", "chamber": "chamber_mean"}



class ActionSpectrum:
    """Relative response at wavelengths (nm): ``interpolation`` "pchip", "spline" (cubic,
    not-a-knot, negative overshoot cut to 0) or "linear" between ``knots_nm`` (strictly
    increasing), zero outside [knots_nm[0], knots_nm[-1]]."""

    __slots__ = ("name", "source", "knots_nm", "_values", "_interp")

    def __init__(self, knots_nm, values, *, interpolation="linear", name="action spectrum", source=""):
        w = np.asarray(knots_nm, dtype=np.float64)
        v = np.asarray(values, dtype=np.float64)
        if w.ndim != 1 or w.shape != v.shape or w.size < 2:
            raise InputError(f"action spectrum '{name}': needs matching 1-D wavelengths and values "
                             f"(at least 2), got shapes {w.shape} and {v.shape}")
        if not (np.all(np.isfinite(w)) and np.all(np.isfinite(v))) or np.any(w <= 0):
            raise InputError(f"action spectrum '{name}': wavelengths must be finite and > 0 nm and "
                             "values finite")
        if np.any(np.diff(w) <= 0):
            raise InputError(f"action spectrum '{name}': wavelengths must be strictly increasing")
        if np.any(v < 0):
            raise InputError(f"action spectrum '{name}': negative response {v.min():g}")
        if interpolation not in ("pchip", "spline", "linear"):
            raise InputError(f"interpolation must be 'pchip', 'spline' or 'linear', got {interpolation!r}")
        self.name, self.source = name, source
        self.knots_nm = w
        self.knots_nm.flags.writeable = False
        self._values = v
        self._interp = None
        if interpolation == "pchip":
            # SciPy on first use: enabling the Blender extension must not wait for it
            from scipy.interpolate import PchipInterpolator
            self._interp = PchipInterpolator(w, v, extrapolate=False)
        elif interpolation == "spline":
            from scipy.interpolate import CubicSpline
            spline = CubicSpline(w, v, extrapolate=False)
            self._interp = lambda x: np.maximum(spline(x), 0.0)

    @property
    def range_nm(self):
        return float(self.knots_nm[0]), float(self.knots_nm[-1])

    def __call__(self, wavelengths_nm):
        x = np.asarray(wavelengths_nm, dtype=np.float64)
        inside = (x >= self.knots_nm[0]) & (x <= self.knots_nm[-1])
        if self._interp is None:
            y = np.interp(x, self.knots_nm, self._values)
        else:
            y = np.nan_to_num(self._interp(x))
        return np.where(inside, y, 0.0)

    def __repr__(self):
        lo, hi = self.range_nm
        return f"ActionSpectrum({self.name!r}, {self.knots_nm.size} knots, {lo:g}-{hi:g} nm)"


def read_table_csv(path, columns):
    """Columns of a numeric CSV preset: ``#`` comment lines, one header line naming the columns,
    then rows of numbers. Returns ``{name: array}`` for ``columns`` (the first named column is
    usually ``wavelength_nm``). Errors name the file, the line and the field."""
    path = Path(path)
    header, rows = None, []
    for number, fields, raw in data_lines(path, "plant preset file"):
        if header is None:
            header = fields
            missing = [c for c in columns if c not in header]
            if missing:
                raise InputError(f"plant preset file {str(path)!r}, line {number}: header "
                                 f"{header} lacks column(s) {missing}")
            continue
        if len(fields) != len(header):
            raise InputError(f"plant preset file {str(path)!r}, line {number}: expected "
                             f"{len(header)} fields ({', '.join(header)}), got {raw.strip()!r}")
        try:
            rows.append([float(f) for f in fields])
        except ValueError:
            raise InputError(f"plant preset file {str(path)!r}, line {number}: fields must be "
                             f"numbers, got {raw.strip()!r}") from None
    if len(rows) < 2:
        raise InputError(f"plant preset file {str(path)!r}: needs at least two data rows, found {len(rows)}")
    table = np.array(rows)
    return {c: table[:, header.index(c)] for c in columns}


@functools.lru_cache(maxsize=None)
def mccree_rqe(growth="field") -> ActionSpectrum:
    """McCree (1972a) relative quantum efficiency, PCHIP between the 25 nm points, zero outside
    350-725 nm. ``growth``: "field" (Table IV mean; the GPUFlux paper's Figure 18, default) or
    "chamber" (Table III mean)."""
    if growth not in MCCREE_COLUMNS:
        raise InputError(f"McCree RQE growth must be one of {sorted(MCCREE_COLUMNS)}, got {growth!r}")
    col = MCCREE_COLUMNS[growth]
    t = read_table_csv(MCCREE_RQE_FILE, ("wavelength_nm", col))
    try:
        return ActionSpectrum(t["wavelength_nm"], t[col], interpolation="pchip",
                              name=f"McCree 1972a RQE ({growth})",
                              source="McCree (1972) Agric. Meteorol. 9:191-216")
    except InputError as exc:
        raise InputError(f"plant preset file {str(MCCREE_RQE_FILE)!r}, column {col!r}: {exc}") from None


def read_phytochrome_csv(path, interpolation="spline"):
    """Phytochrome photoconversion cross-sections from a ``wavelength_nm,sigma_r,sigma_fr`` CSV:
    a pair (sigma_R, sigma_FR) of :class:`ActionSpectrum`, both in the file's unit, interpolated
    by cubic spline as photobiologyPlants does (Aphalo), whose published PSS values the tests
    reproduce; ``interpolation="linear"`` moves a far-red PSS by several per cent."""
    t = read_table_csv(path, ("wavelength_nm", "sigma_r", "sigma_fr"))
    try:
        return (ActionSpectrum(t["wavelength_nm"], t["sigma_r"], interpolation=interpolation,
                               name="phytochrome sigma_R", source=str(path)),
                ActionSpectrum(t["wavelength_nm"], t["sigma_fr"], interpolation=interpolation,
                               name="phytochrome sigma_FR", source=str(path)))
    except InputError as exc:
        raise InputError(f"plant preset file {str(path)!r}: {exc}") from None


def default_phytochrome_cross_sections():
    """The Sager et al. (1988) table if a user put ``presets/plant/sager1988_phytochrome.csv``
    there (it is not shipped: no citable public copy), else the shipped Mancinelli (1994)
    compilation of type I phytochrome cross-sections."""
    if SAGER_PHYTOCHROME_FILE.is_file():
        return read_phytochrome_csv(SAGER_PHYTOCHROME_FILE)
    return read_phytochrome_csv(MANCINELLI_PHYTOCHROME_FILE)
