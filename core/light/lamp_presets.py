"""The lamp library: horticultural luminaires (photometry + spectrum + output) and daylight spectra.

Each preset is a folder ``presets/lamps/<name>/`` holding ``preset.json``; a luminaire (kind
"luminaire") also holds its spectrum (``spectrum.csv``, a relative SPD with a provenance header)
and its light distribution (``<name>.ies``, IES LM-63-2002); a daylight preset (kind "daylight")
names one of the spectra of ``presets/lamps/daylight/`` (core.daylight.daylight_spectra). The files are written by
``tools/build_lamp_presets.py`` and read and checked here on first use: a missing file, bad JSON,
a missing or non-numeric field, or figures that disagree with the spectrum or the distribution
by more than 0.5 % raise :class:`InputError` naming the file and the field.

A preset's files must lie in its folder or below it, and a daylight preset's spectrum in the
library's ``daylight/`` folder (``..`` and symlinks followed); a field naming any other file is
refused before the file is opened, so that a preset cannot have any other file read (issue 12).

A luminaire's figures (``preset.json``; units in its ``units`` object) are tied together as a
data sheet and :mod:`.lamp_output` tie them: PPF (µmol/s, 400-700 nm, ANSI/ASABE S640) =
electrical W × photosynthetic photon efficacy (µmol/J); radiant power (W over the SPD's range) =
PPF / (PPF per radiant watt of the SPD); luminous flux (lm) = radiant power × the SPD's luminous
efficacy of radiation, which is also the zonal flux of the IES table; YPF (µmol/s) weights the
photons with McCree's (1972) RQE (Sager et al. 1988; core.plant.plant_figures).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..daylight.daylight_spectra import DAYLIGHT_SPECTRA, daylight_spectrum
from ..errors import InputError
from ..preset_labels import lamp_label
from .lamp_output import OUTPUT_FIELDS, luminous_efficacy_lm_w, ppf_per_watt_umol_j
from .photometric_lamp import PhotometricLamp
from .photometry import Photometry, is_file
from .photometry_files import read_photometry
from ..plant.plant_figures import eppfd, ypf
from ..spectra.spectrum import Spectrum
from ..spectra.spectrum_io import read_spectrum_csv
from ..spectra.units import spectrum_watts_per_umol_s

LAMP_PRESETS_DIR = Path(__file__).resolve().parents[2] / "presets" / "lamps"
KINDS = ("luminaire", "daylight")
DAYLIGHT_FOLDER = "daylight"  # the library's folder of daylight spectra, which daylight presets name
TOLERANCE = 0.005  # relative agreement required between stated and recomputed figures
LUMINAIRE_SPECTRUM_NM = (380.0, 780.0)  # a luminaire's SPD must cover at least this range
LUMINAIRE_NUMBERS = ("electrical_w", "ppf_umol_s", "efficacy_umol_j", "luminous_flux_lm",
                     "radiant_power_w", "ypf_umol_s")
DAYLIGHT_NUMBERS = ("ppf_per_radiant_w_umol_j", "luminous_efficacy_lm_w")
_COMMON = ("name", "kind", "description", "provenance", "references", "units", "spectrum_file")
_REQUIRED = {"luminaire": _COMMON + LUMINAIRE_NUMBERS + ("photometry_file", "beam", "distribution",
                                                        "mounting"),
             "daylight": _COMMON + DAYLIGHT_NUMBERS}
_cache: dict = {}


def spectrum_figures(spectrum: Spectrum, ppf_umol_s: float) -> dict:
    """Figures of a lamp of SPD ``spectrum`` (any scale) emitting ``ppf_umol_s`` (µmol/s in
    400-700 nm): ``radiant_power_w`` (over the SPD's range), ``luminous_flux_lm``, ``ypf_umol_s``
    (McCree 1972 RQE; Sager et al. 1988), ``eppf_umol_s`` (400-750 nm; Zhen & Bugbee 2020) and
    ``photon_flux_umol_s`` (whole SPD). The builder and the checks both use it."""
    radiant = ppf_umol_s / ppf_per_watt_umol_j(spectrum)
    absolute = spectrum.values * (radiant / spectrum.integral())  # W/nm
    w = spectrum.wavelengths_nm
    return {"radiant_power_w": radiant, "luminous_flux_lm": radiant * luminous_efficacy_lm_w(spectrum),
            "ypf_umol_s": float(ypf(w, absolute)), "eppf_umol_s": float(eppfd(w, absolute)),
            "photon_flux_umol_s": radiant / spectrum_watts_per_umol_s(spectrum)}


@dataclass(frozen=True, eq=False)
class LampPreset:
    """One preset of the lamp library. ``metadata`` is the parsed ``preset.json`` (shared by every
    caller: copy it before changing it); ``photometry`` is None for daylight; ``path`` is the
    preset's folder."""

    name: str
    kind: str
    description: str
    metadata: dict
    spectrum: Spectrum
    photometry: Photometry | None
    path: Path

    @property
    def ppf_umol_s(self) -> float | None:
        """The luminaire's stated PPF (µmol/s, 400-700 nm); None for daylight."""
        return self.metadata.get("ppf_umol_s")

    def lamp(self, position=(0.0, 0.0, 0.0), orientation=None, name=None, **output) -> PhotometricLamp:
        """A :class:`PhotometricLamp` of this luminaire at ``position`` (m), turned by
        ``orientation`` (3×3 rotation; None: γ = 0 straight down, C = 0 along +x). It emits the
        preset's PPF unless an output keyword of :class:`PhotometricLamp` (``power``,
        ``luminous_flux_lm``, ``ppf_umol_s``, ``electrical_w`` with ``efficacy_umol_j``,
        ``photon_flux_umol_s``) is given, which replaces it."""
        if self.photometry is None:
            raise InputError(f"lamp preset {self.name!r} is a daylight spectrum, not a luminaire: use its "
                             f".spectrum with gf.SunLamp or a sky lamp")
        unknown = sorted(set(output) - set(OUTPUT_FIELDS) - {"efficacy_umol_j"})
        if unknown:
            raise InputError(f"lamp preset {self.name!r}: unknown output keyword {unknown[0]!r}; use one "
                             f"of {', '.join(OUTPUT_FIELDS)} (electrical_w with efficacy_umol_j)")
        output = output or {"ppf_umol_s": self.metadata["ppf_umol_s"]}
        return PhotometricLamp(self.photometry, position, orientation, spectrum=self.spectrum,
                               name=name or self.name, **output)

    def __repr__(self):
        return f"LampPreset({self.name!r}, {self.kind})"


def lamp_presets(kind=None, directory=None) -> list[str]:
    """Names of the presets in ``directory`` (the shipped library by default), sorted; ``kind``
    "luminaire" or "daylight" keeps those only (read from each ``preset.json``)."""
    if kind is not None and kind not in KINDS:
        raise InputError(f"lamp preset kind must be one of {', '.join(KINDS)} or None, got {kind!r}")
    root = Path(directory) if directory is not None else LAMP_PRESETS_DIR
    names = sorted(p.parent.name for p in root.glob("*/preset.json"))
    if kind is None:
        return names
    return [n for n in names if _read_json(root / n / "preset.json").get("kind") == kind]


def lamp_preset_labels(kind=None, directory=None) -> dict[str, tuple[str, str]]:
    """Name → (label, description) of the presets of ``kind`` (as :func:`lamp_presets`), from each
    ``preset.json`` alone (core/preset_labels.py): for menus, without reading spectra or tables."""
    root = Path(directory) if directory is not None else LAMP_PRESETS_DIR
    docs = {n: _read_json(root / n / "preset.json") for n in lamp_presets(kind, root)}
    return {n: (lamp_label(doc), str(doc.get("description", ""))) for n, doc in docs.items()}


def lamp_preset(name: str, directory=None) -> LampPreset:
    """The preset ``name`` (see :func:`lamp_presets`), read and validated on first use and kept
    until one of its files changes."""
    root = Path(directory) if directory is not None else LAMP_PRESETS_DIR
    names = lamp_presets(directory=root)
    if name not in names:
        raise InputError(f"unknown lamp preset {name!r}; choose one of {', '.join(names)}")
    folder = (root / name).resolve()
    cached = _cache.get(folder)
    if cached is not None and _stamps(cached[0]) == cached[1]:
        return cached[2]
    preset, paths = _load(folder, root.resolve())
    _cache[folder] = (paths, _stamps(paths), preset)
    return preset


def _stamps(paths):
    return tuple((p.stat().st_mtime_ns, p.stat().st_size) if p.is_file() else None for p in paths)


def _shown(value, limit=60) -> str:
    """``repr(value)`` for an error message (printable), cut after ``limit`` characters."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + "..."


def _read_json(path: Path) -> dict:
    where = f"lamp preset file {str(path)!r}"
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise InputError(f"{where}: not valid JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}") from None
    except RecursionError:
        raise InputError(f"{where}: not valid JSON: nested too deeply") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{where} cannot be read: {exc}") from None
    if not isinstance(doc, dict):
        raise InputError(f"{where}: the top level must be a JSON object")
    return doc


def _number(where, doc, key):
    value = doc[key]
    try:
        finite = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    except OverflowError:  # a JSON integer too large for a float
        finite = False
    if not finite or value <= 0:
        raise InputError(f"{where}: field '{key}' must be a finite number > 0, got {_shown(value)}")
    return float(value)


def _agrees(where, key, stated, computed, how):
    if abs(stated - computed) > TOLERANCE * abs(computed):
        raise InputError(f"{where}: field '{key}' is {stated:g} but {how} gives {computed:.6g} "
                         f"({100 * (stated / computed - 1):+.2f} %, more than {100 * TOLERANCE:g} %)")


def _file(where, folder, doc, key, inside=None):
    """The file that field ``key`` names relative to ``folder``, resolved; it must lie in ``inside``
    (``folder`` by default, both resolved) or below it, else it is refused unopened."""
    value = doc[key]
    if not isinstance(value, str) or not value.strip():
        raise InputError(f"{where}: field '{key}' must name a file")
    inside = folder if inside is None else inside
    try:
        path = (folder / value).resolve()
    except (OSError, ValueError, RuntimeError):  # a NUL in the name, a symlink loop
        raise InputError(f"{where}: field '{key}' names {_shown(value)}, which is not a usable file name") from None
    if not path.is_relative_to(inside):
        raise InputError(f"{where}: field '{key}' names {_shown(value)}, outside the folder {str(inside)!r}; "
                         f"the file must lie in that folder or below it")
    if not is_file(path):
        raise InputError(f"{where}: field '{key}' names {_shown(value)}, but {_shown(str(path), 300)} does not exist")
    return path


def _load(folder: Path, root: Path):
    path = folder / "preset.json"
    where = f"lamp preset file {str(path)!r}"
    doc = _read_json(path)
    kind = doc.get("kind")
    if kind not in KINDS:
        raise InputError(f"{where}: field 'kind' must be one of {', '.join(KINDS)}, got {_shown(kind)}")
    for key in _REQUIRED[kind]:
        if key not in doc:
            raise InputError(f"{where}: field '{key}' is missing")
    for key in ("name", "description"):
        if not isinstance(doc[key], str) or not doc[key].strip():
            raise InputError(f"{where}: field '{key}' must be a non-empty string")
    if doc["name"] != folder.name:
        raise InputError(f"{where}: field 'name' is {_shown(doc['name'])} but the folder is {folder.name!r}; "
                         "they must match")
    for key in ("provenance", "units"):
        if not isinstance(doc[key], dict) or not doc[key]:
            raise InputError(f"{where}: field '{key}' must be a non-empty object")
    if not isinstance(doc["references"], list) or not all(isinstance(r, str) and r for r in doc["references"]):
        raise InputError(f"{where}: field 'references' must be a list of citations")
    numbers = {k: _number(where, doc, k) for k in (LUMINAIRE_NUMBERS if kind == "luminaire" else DAYLIGHT_NUMBERS)}
    spectrum_path = _file(where, folder, doc, "spectrum_file",
                          (root / DAYLIGHT_FOLDER).resolve() if kind == "daylight" else None)
    if kind == "daylight":
        spectrum = _daylight(where, doc, spectrum_path, numbers)
        return LampPreset(doc["name"], kind, doc["description"], doc, spectrum, None, folder), (path, spectrum_path)
    spectrum = _luminaire_spectrum(where, doc, spectrum_path)
    ies_path = _file(where, folder, doc, "photometry_file")
    photometry = read_photometry(ies_path, name=doc["name"])  # errors name the file and line
    _agrees(where, "ppf_umol_s", numbers["ppf_umol_s"],
            numbers["radiant_power_w"] * ppf_per_watt_umol_j(spectrum), f"radiant_power_w with {spectrum_path.name}")
    _agrees(where, "efficacy_umol_j", numbers["efficacy_umol_j"], numbers["ppf_umol_s"] / numbers["electrical_w"],
            "ppf_umol_s / electrical_w")
    figures = spectrum_figures(spectrum, numbers["ppf_umol_s"])
    for key in ("luminous_flux_lm", "ypf_umol_s"):
        _agrees(where, key, numbers[key], figures[key], f"ppf_umol_s with {spectrum_path.name}")
    _agrees(f"{where} with {str(ies_path)!r}", "luminous_flux_lm", numbers["luminous_flux_lm"],
            photometry.luminous_flux_lm, f"zonal integration of {ies_path.name}")
    preset = LampPreset(doc["name"], kind, doc["description"], doc, spectrum, photometry, folder)
    return preset, (path, spectrum_path, ies_path)


def _luminaire_spectrum(where, doc, path):
    spectrum = read_spectrum_csv(path, name=doc["name"])  # errors name the file and line
    w, v = spectrum.wavelengths_nm, spectrum.values
    lo, hi = LUMINAIRE_SPECTRUM_NM
    if w[0] > lo or w[-1] < hi:
        raise InputError(f"{where}: field 'spectrum_file': {path.name} covers {w[0]:g}-{w[-1]:g} nm; a "
                         f"luminaire's spectrum must cover at least {lo:g}-{hi:g} nm")
    if np.any(v < 0) or not np.any(v > 0):
        raise InputError(f"{where}: field 'spectrum_file': {path.name} must have values >= 0, not all 0")
    return spectrum


def _daylight(where, doc, path, numbers):
    if path.suffix != ".csv" or path.stem not in DAYLIGHT_SPECTRA:
        raise InputError(f"{where}: field 'spectrum_file' must name one of the daylight spectra "
                         f"({', '.join(s + '.csv' for s in DAYLIGHT_SPECTRA)})")
    spectrum = daylight_spectrum(path.stem, directory=path.parent)  # checked there, errors name the file
    per_w = ppf_per_watt_umol_j(spectrum)
    _agrees(where, "ppf_per_radiant_w_umol_j", numbers["ppf_per_radiant_w_umol_j"], per_w, path.name)
    _agrees(where, "luminous_efficacy_lm_w", numbers["luminous_efficacy_lm_w"], luminous_efficacy_lm_w(spectrum),
            path.name)
    if doc.get("irradiance_w_m2") is not None:
        irradiance = _number(where, doc, "irradiance_w_m2")
        _agrees(where, "irradiance_w_m2", irradiance, spectrum.integral(), f"the integral of {path.name}")
        for key, per_watt in (("ppfd_umol_m2_s", per_w), ("illuminance_lx", luminous_efficacy_lm_w(spectrum))):
            if key not in doc:
                raise InputError(f"{where}: field '{key}' is missing (irradiance_w_m2 is given)")
            _agrees(where, key, _number(where, doc, key), irradiance * per_watt, f"irradiance_w_m2 with {path.name}")
    return spectrum
