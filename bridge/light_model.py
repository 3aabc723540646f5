"""The light-model panel's properties (``scene.greenflux``) and the TraceSettings they stand for, in
one table (bpy-free: the properties are read and set as attributes).

:data:`PANEL_FIELDS` maps each TraceSettings field the panel holds to the properties that hold it:
one number (photons, seed), three (the wavelength grid), an enum (spectral), or a switch and a
value (the cut-off, the target error: off reads as 0 or None). :func:`settings_from_props` reads
the panel through it, and :func:`write_settings` sets the panel through it, as the trace presets
do (:func:`apply_preset`). The fields the panel does not hold (``NOT_ON_PANEL``) keep
TraceSettings' defaults.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Callable

from ..core.errors import InputError
from ..core.settings import TraceSettings
from ..core.spectra.spectrum import SpectralGrid
from ..core.trace_presets import trace_preset
from . import ExportError, typed

# TraceSettings fields with no property on the panel: they keep their defaults there.
NOT_ON_PANEL = ("dispatch_photons", "target")
# A preset's photon count is the upper bound of a target-accuracy run: at least this many.
PRESET_PHOTON_CAP = 100_000_000


@dataclass(frozen=True)
class PanelField:
    """One TraceSettings ``field`` held by the ``props`` of ``scene.greenflux``: ``read(props)``
    gives its value, ``write(props, value)`` sets the properties to hold it."""

    field: str
    props: tuple
    read: Callable
    write: Callable


def _number(field: str, prop: str, kind) -> PanelField:
    return PanelField(field, (prop,), lambda p: kind(getattr(p, prop)), lambda p, v: setattr(p, prop, kind(v)))


def _switched(field: str, switch: str, on, switch_off, prop: str, off) -> PanelField:
    """A value that counts only while ``switch`` reads ``on`` (else it reads as ``off``); writing
    ``off`` sets the switch to ``switch_off`` only where it was on for this field."""
    def read(p):
        return typed(getattr(p, prop)) if getattr(p, switch) == on else off

    def write(p, value):
        if value != off:
            setattr(p, switch, on)
            setattr(p, prop, value)
        elif getattr(p, switch) == on:
            setattr(p, switch, switch_off)
    return PanelField(field, (switch, prop), read, write)


# Blender's IntProperty holds 32-bit counts: photons are a count times a unit (photons_unit).
PHOTON_UNITS = {"ONE": 1, "THOUSAND": 1_000, "MILLION": 1_000_000}
INT_PROPERTY_MAX = 2**31 - 1


def panel_photons(props) -> int:
    """The photon count the panel holds: ``photons`` times its unit."""
    return int(props.photons) * PHOTON_UNITS[props.photons_unit]


def photon_count_in_units(photons: int) -> tuple[str, int]:
    """(unit, count) holding ``photons`` in Blender's 32-bit integer: in photons where it fits,
    else in millions, else thousands, where it is a whole number of them (InputError otherwise)."""
    photons = int(photons)
    for unit in ("ONE", "MILLION", "THOUSAND"):  # photons where they fit, else the shortest count
        factor = PHOTON_UNITS[unit]
        if photons % factor == 0 and 1 <= photons // factor <= INT_PROPERTY_MAX:
            return unit, photons // factor
    raise InputError(f"photons: {photons} cannot be held by the panel: above {INT_PROPERTY_MAX:,} give a whole "
                     "number of thousands or millions")


def set_panel_photons(props, photons: int):
    """Hold ``photons`` on the panel (photon_count_in_units)."""
    props.photons_unit, props.photons = photon_count_in_units(photons)


def _read_grid(p) -> tuple:
    return typed(p.wavelength_min_nm), typed(p.wavelength_max_nm), typed(p.bucket_width_nm)


def _write_grid(p, grid):
    grid = SpectralGrid.coerce(grid)
    p.wavelength_min_nm, p.wavelength_max_nm, p.bucket_width_nm = grid.start_nm, grid.end_nm, grid.width_nm


def _write_time_limit(p, seconds):
    p.time_limit_s = 0.0 if seconds is None else float(seconds)


PANEL_FIELDS = (
    PanelField("photons", ("photons", "photons_unit"), panel_photons, set_panel_photons),
    _number("max_depth", "max_depth", int),
    _number("seed", "seed", int),
    PanelField("wavelengths", ("wavelength_min_nm", "wavelength_max_nm", "bucket_width_nm"), _read_grid, _write_grid),
    _switched("min_power", "cutoff", "MIN_POWER", "NONE", "min_power", 0.0),
    _switched("roulette", "cutoff", "ROULETTE", "NONE", "roulette_threshold", 0.0),
    PanelField("spectral", ("spectral",), lambda p: p.spectral.lower(), lambda p, v: setattr(p, "spectral", v.upper())),
    _number("batches_asked", "batches", int),
    _number("stratified", "stratified", bool),
    PanelField("sensor_direct", ("sensor_direct",), lambda p: p.sensor_direct.lower(),
               lambda p, v: setattr(p, "sensor_direct", v.upper())),
    PanelField("sensor_points", ("sensor_points",), lambda p: int(p.sensor_points) or None,
               lambda p, v: setattr(p, "sensor_points", 0 if v is None else int(v))),
    _switched("target_error", "use_target_error", True, False, "target_error", None),
    PanelField("time_limit", ("time_limit_s",), lambda p: typed(p.time_limit_s) if p.time_limit_s > 0.0 else None,
               _write_time_limit),
)
_BY_FIELD = {f.field: f for f in PANEL_FIELDS}


def settings_from_props(props) -> TraceSettings:
    """The TraceSettings of ``scene.greenflux`` (InputError naming the field for a bad one): with
    ``use_target_error`` a target-accuracy run (photons then the upper bound), with a time limit
    above 0 one that stops then."""
    return TraceSettings(**{f.field: f.read(props) for f in PANEL_FIELDS})


def scene_settings(bl_scene) -> TraceSettings:
    """The TraceSettings of ``bl_scene``'s light model; ExportError naming the scene for a bad one."""
    try:
        return settings_from_props(bl_scene.greenflux)
    except InputError as exc:
        raise ExportError(f"scene {bl_scene.name!r} light-model settings: {exc}") from None


def write_settings(props, values: dict):
    """Set ``scene.greenflux`` to hold ``values`` (TraceSettings field → value, or a whole
    TraceSettings: its fields the panel holds); the other properties are left as they are.
    Values are checked as settings first (InputError naming the field), so nothing is set for a
    bad one."""
    if isinstance(values, TraceSettings):
        values = {f.field: getattr(values, f.field) for f in PANEL_FIELDS}
    unknown = [name for name in values if name not in _BY_FIELD]
    if unknown:
        init = {f.name for f in fields(TraceSettings) if f.init}
        why = "the panel has no property for it" if unknown[0] in init else "no such TraceSettings field"
        raise InputError(f"light model: cannot set {unknown[0]!r} ({why})")
    TraceSettings(**values)
    if "photons" in values:  # refused before anything is set
        photon_count_in_units(values["photons"])
    for name, value in values.items():
        _BY_FIELD[name].write(props, value)


def apply_preset(props, name: str):
    """Set ``scene.greenflux`` to trace preset ``name`` (core/trace_presets.py): its fields, the
    cut-off off (depth only), and photons as the run's upper bound (at least PRESET_PHOTON_CAP)."""
    write_settings(props, {**trace_preset(name), "min_power": 0.0, "roulette": 0.0,
                           "photons": max(panel_photons(props), PRESET_PHOTON_CAP)})
