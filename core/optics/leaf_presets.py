"""The leaf library: PROSPECT-D parameter sets with provenance, one JSON file per leaf.

Each ``presets/leaves/<name>.json`` holds ``name`` (the file's stem), ``description``, optional
``species``, ``parameters`` (the seven PROSPECT-D traits of :class:`ProspectParameters`),
``units`` (stating the unit of each trait, checked against the model's), ``provenance`` (one
non-empty note per trait: its source, or the assumption it rests on) and ``references``. A file
is read and checked on first use; errors name the file and the field.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from ..preset_labels import leaf_label
from .material import Material
from .prospect import DEFAULT_ALPHA_DEG, LeafOptics, ProspectParameters, prospect_d

LEAF_PRESETS_DIR = Path(__file__).resolve().parents[2] / "presets" / "leaves"
PARAMETER_UNITS = {"n": "1", "cab": "ug/cm2", "car": "ug/cm2", "anth": "ug/cm2",
                   "cbrown": "arbitrary units", "cw": "g/cm2 (= cm of water)", "cm": "g/cm2"}
_REQUIRED = ("name", "description", "parameters", "units", "provenance", "references")
_OPTIONAL = ("species",)
_cache: dict = {}


@dataclass(frozen=True)
class LeafPreset:
    """One leaf of the library: PROSPECT-D ``parameters`` with a ``provenance`` note per trait,
    ``references`` (citations) and the ``path`` of its file."""

    name: str
    description: str
    species: str | None
    parameters: ProspectParameters
    provenance: dict
    references: tuple
    path: Path

    def optics(self, extend_below_400_nm=False, alpha_deg=DEFAULT_ALPHA_DEG) -> LeafOptics:
        """PROSPECT-D reflectance and transmittance of this leaf (see :func:`prospect_d`)."""
        return prospect_d(**self.parameters.as_dict(), alpha_deg=alpha_deg,
                          extend_below_400_nm=extend_below_400_nm)

    def material(self, name=None, extend_below_400_nm=True) -> Material:
        """A GreenFlux :class:`Material` for this leaf, the same on both sides. Extended below
        400 nm by default (R and T held at their 400 nm values), so that a 300-800 nm trace does
        not see a black leaf in the UV; pass False for PROSPECT-D's own 400-2500 nm only."""
        return self.optics(extend_below_400_nm).material(name or f"leaf {self.name}")


def leaf_presets(directory=None) -> list[str]:
    """Names of the leaf presets in ``directory`` (the shipped library by default), sorted."""
    directory = Path(directory) if directory is not None else LEAF_PRESETS_DIR
    return sorted(p.stem for p in directory.glob("*.json"))


def leaf_preset_labels(directory=None) -> dict[str, tuple[str, str]]:
    """Name → (label, description) of the leaf presets (core/preset_labels.py), for menus; a file
    that does not load is labelled by its name (its error comes when it is chosen)."""
    out = {}
    for name in leaf_presets(directory):
        try:
            leaf = leaf_preset(name, directory)
        except InputError:
            out[name] = (name, "")
            continue
        out[name] = (leaf_label({"name": name, "species": leaf.species, "description": leaf.description}),
                     leaf.description)
    return out


def leaf_preset(name: str, directory=None) -> LeafPreset:
    """The leaf preset ``name`` (see :func:`leaf_presets`), read and validated on first use."""
    directory = Path(directory) if directory is not None else LEAF_PRESETS_DIR
    names = leaf_presets(directory)
    if name not in names:
        raise InputError(f"unknown leaf preset {name!r}; choose one of {', '.join(names)}")
    path = (directory / f"{name}.json").resolve()
    stamp = path.stat().st_mtime_ns
    cached = _cache.get(path)
    if cached is None or cached[0] != stamp:
        cached = (stamp, _load(path))
        _cache[path] = cached
    return cached[1]


def _load(path: Path) -> LeafPreset:
    where = f"leaf preset file {str(path)!r}"
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise InputError(f"{where}: not valid JSON at line {exc.lineno}, column {exc.colno}: "
                         f"{exc.msg}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{where} cannot be read: {exc}") from None
    if not isinstance(doc, dict):
        raise InputError(f"{where}: the top level must be a JSON object")
    for key in _REQUIRED:
        if key not in doc:
            raise InputError(f"{where}: field '{key}' is missing")
    unknown = sorted(set(doc) - set(_REQUIRED) - set(_OPTIONAL))
    if unknown:
        raise InputError(f"{where}: unknown field '{unknown[0]}'")
    for key in ("name", "description") + (("species",) if "species" in doc else ()):
        if not isinstance(doc[key], str) or not doc[key].strip():
            raise InputError(f"{where}: field '{key}' must be a non-empty string")
    if doc["name"] != path.stem:
        raise InputError(f"{where}: field 'name' is {doc['name']!r} but the file is "
                         f"{path.name!r}; they must match")
    traits = _trait_table(where, doc, "parameters")
    units = _trait_table(where, doc, "units")
    for key, unit in PARAMETER_UNITS.items():
        if units[key] != unit:
            raise InputError(f"{where}: field 'units.{key}' is {units[key]!r}; PROSPECT-D "
                             f"takes {key} in {unit!r}")
    provenance = _trait_table(where, doc, "provenance")
    for key, note in provenance.items():
        if not isinstance(note, str) or not note.strip():
            raise InputError(f"{where}: field 'provenance.{key}' must be a non-empty string "
                             "naming the source or the assumption")
    references = doc["references"]
    if (not isinstance(references, list) or not references
            or not all(isinstance(r, str) and r.strip() for r in references)):
        raise InputError(f"{where}: field 'references' must be a non-empty list of citations")
    for key, value in traits.items():
        try:
            ProspectParameters(**{key: value})
        except InputError as exc:
            raise InputError(f"{where}: field 'parameters.{key}': {exc}") from None
    return LeafPreset(doc["name"], doc["description"], doc.get("species"),
                      ProspectParameters(**traits), dict(provenance), tuple(references), path)


def _trait_table(where, doc, field):
    """``doc[field]`` as a dict with exactly the seven PROSPECT-D trait keys."""
    table = doc[field]
    if not isinstance(table, dict):
        raise InputError(f"{where}: field '{field}' must be an object with the keys "
                         f"{', '.join(PARAMETER_UNITS)}")
    for key in PARAMETER_UNITS:
        if key not in table:
            raise InputError(f"{where}: field '{field}.{key}' is missing")
    extra = sorted(set(table) - set(PARAMETER_UNITS))
    if extra:
        raise InputError(f"{where}: field '{field}.{extra[0]}' is not a PROSPECT-D trait "
                         f"({', '.join(PARAMETER_UNITS)})")
    return table
