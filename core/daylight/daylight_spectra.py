"""Daylight spectra shipped as data: ASTM G173-03 reference solar spectra and CIE illuminant D65.

The files live in ``presets/lamps/daylight/`` as ``wavelength_nm,value`` CSV with a ``#`` header
stating the standard, conditions, unit and the package and version they were taken from; they
are written by ``tools/make_daylight_spectra.py`` (from pvlib and colour-science) and read and
checked here on first use, with errors that name the file.

- ``astm_g173_extraterrestrial``, ``astm_g173_global``, ``astm_g173_direct``,
  ``astm_g173_diffuse``: spectral irradiance in W m^-2 nm^-1, 280-4000 nm. ASTM G173-03 gives
  the extraterrestrial spectrum (1348.0 W m^-2), global on a 37 deg tilted surface facing the
  sun at air mass 1.5 (1000.4 W m^-2) and direct normal + circumsolar (900.1 W m^-2). "diffuse"
  is not a table of the standard but global minus direct clipped at 0 (about 100 W m^-2): it
  under-counts the tilted plane's diffuse light by ~2 % of the direct beam and includes
  ground-reflected light; it is meant for its spectral shape (see the file's header).
- ``cie_d65``: CIE standard illuminant D65 (ISO 11664-2), relative, 100 at 560 nm, 300-780 nm.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from ..spectra.spectrum import Spectrum
from ..spectra.spectrum_io import read_spectrum_csv

DAYLIGHT_DIR = Path(__file__).resolve().parents[2] / "presets" / "lamps" / "daylight"

# name -> (title, unit, (first_nm, last_nm) the file must cover exactly)
DAYLIGHT_SPECTRA = {
    "astm_g173_extraterrestrial": ("ASTM G173-03 extraterrestrial", "W m^-2 nm^-1",
                                   (280.0, 4000.0)),
    "astm_g173_global": ("ASTM G173-03 global tilt", "W m^-2 nm^-1", (280.0, 4000.0)),
    "astm_g173_direct": ("ASTM G173-03 direct normal + circumsolar", "W m^-2 nm^-1",
                         (280.0, 4000.0)),
    "astm_g173_diffuse": ("ASTM G173-03 global - direct (diffuse approximation)",
                          "W m^-2 nm^-1", (280.0, 4000.0)),
    "cie_d65": ("CIE D65", "relative (100 at 560 nm)", (300.0, 780.0)),
}
_cache: dict = {}


def daylight_spectrum_names() -> tuple[str, ...]:
    """Names accepted by :func:`daylight_spectrum`."""
    return tuple(DAYLIGHT_SPECTRA)


def daylight_spectrum_unit(name: str) -> str:
    """The unit of the values of daylight spectrum ``name`` ("W m^-2 nm^-1" or "relative")."""
    return DAYLIGHT_SPECTRA[_known(name)][1]


def daylight_spectrum(name: str, directory=None) -> Spectrum:
    """The daylight spectrum ``name`` (see the module docstring for names and units), read
    from its file and checked on first use. ``directory`` replaces the shipped folder."""
    _known(name)
    path = (Path(directory) if directory is not None else DAYLIGHT_DIR) / f"{name}.csv"
    if not path.is_file():
        raise InputError(f"daylight spectrum file {str(path)!r} is missing; run "
                         "tools/make_daylight_spectra.py to write it")
    stamp = path.stat().st_mtime_ns
    cached = _cache.get(path)
    if cached is None or cached[0] != stamp:
        cached = (stamp, _load(name, path))
        _cache[path] = cached
    return cached[1]


def _load(name, path):
    title, unit, (first_nm, last_nm) = DAYLIGHT_SPECTRA[name]
    raw = read_spectrum_csv(path, name=title)  # errors name the file and line
    where = f"daylight spectrum file {str(path)!r}"
    w, v = raw.wavelengths_nm, raw.values
    if not (np.isclose(w[0], first_nm) and np.isclose(w[-1], last_nm)):
        raise InputError(f"{where}: expected wavelengths {first_nm:g}-{last_nm:g} nm, "
                         f"found {w[0]:g}-{w[-1]:g} nm")
    negative = np.flatnonzero(v < 0.0)
    if negative.size:
        i = negative[0]
        raise InputError(f"{where}: value {v[i]:g} at {w[i]:g} nm is negative")
    header = "\n".join(line for line in path.read_text(encoding="utf-8-sig").splitlines()
                       if line.startswith("#"))
    if unit.split(" (")[0] not in header:
        raise InputError(f"{where}: its header does not state the unit {unit!r}")
    return Spectrum(w, v, name=title)


def _known(name):
    if name not in DAYLIGHT_SPECTRA:
        raise InputError(f"unknown daylight spectrum {name!r}; choose one of "
                         f"{', '.join(DAYLIGHT_SPECTRA)}")
    return name
