"""Blender lights as core lamps, in world space and metres.

Point → PointLamp at the light's world position. Spot → SpotLamp along the light's -Z with
half_angle = spot_size / 2 and soft_edge = spot_blend · half_angle. Sun → SunLamp along -Z.
Area → AreaLamp facing -Z with its height along +Y: square (size × size), rectangle
(size × size_y), disk (radius size / 2), ellipse (radii size / 2, size_y / 2), the object's X and
Y scale and the scene's unit scale applied to the sizes.

Output (``light.greenflux.power_mode``): BLENDER reads Blender's Power as radiant W (a sun's
Strength as W/m² normal to the beam), RADIANT uses ``power_w``, PHOTON ``photon_flux_umol_s``
(a sun's as µmol m⁻² s⁻¹). Irradiance is per area and is not rescaled by the unit scale.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.errors import InputError
from ..core.lamps import AreaLamp, Lamp, PointLamp, SpotLamp, SunLamp
from ..core.spectrum_presets import EQUAL_ENERGY, lamp_spectrum
from . import ExportError, typed

_OUTPUT = {  # power_mode -> (where the value is read, core keyword, what the user calls it)
    "BLENDER": (lambda light, props: light.energy, "power", "Blender Power"),
    "RADIANT": (lambda light, props: props.power_w, "power", "Power (W)"),
    "PHOTON": (lambda light, props: props.photon_flux_umol_s, "photon_flux_umol_s", "Photon Flux"),
}


def lamp_from_light(obj, matrix, name, scale_length, files, grid, warnings) -> Lamp | None:
    """The core lamp of the evaluated light object ``obj`` placed by ``matrix`` (4 × 4 world, in
    Blender units), or None (with a warning) when it emits nothing into the traced ``grid``.
    ``name`` names the lamp."""
    light = obj.data  # evaluated: animated and driven Blender values of this frame
    # GreenFlux settings from the original: the evaluated copy is not refreshed when only
    # add-on properties change.
    props = getattr(light.original, "greenflux", None)
    mode = props.power_mode if props is not None else "BLENDER"
    read, keyword, label = _OUTPUT[mode]
    value = typed(read(light, props))
    if light.type == "SUN" and mode == "BLENDER":
        label = "Blender Strength"
    if value < 0.0:
        raise ExportError(f"light {name!r}: {label} is negative ({value:g})")
    if value == 0.0:
        warnings.append(f"light {name!r} has zero {label} and is skipped")
        return None
    spectrum = _spectrum(light, props, name, files)
    if spectrum is not None and not grid.bucket_integrals(spectrum).sum() > 0.0:
        warnings.append(f"light {name!r}: its spectrum {spectrum.name!r} ({spectrum.wavelengths_nm[0]:g}-"
                        f"{spectrum.wavelengths_nm[-1]:g} nm) emits nothing in the traced range "
                        f"{grid.start_nm:g}-{grid.end_nm:g} nm; it is skipped")
        return None
    output = {keyword: value, "spectrum": spectrum, "name": name}

    m = np.asarray(matrix, dtype=np.float64)
    position = m[:3, 3] * scale_length
    direction, up = -m[:3, 2], m[:3, 1]
    try:
        if light.type == "POINT":
            return PointLamp(position, **output)
        if light.type == "SPOT":
            half_angle = typed(math.degrees(light.spot_size) / 2.0)  # 60° spot: 30°, not 29.999999
            soft_edge = min(typed(light.spot_blend) * half_angle, half_angle)
            return SpotLamp(position, direction, half_angle, soft_edge=soft_edge, **output)
        if light.type == "SUN":
            if keyword == "power":
                output["irradiance"] = output.pop("power")
            return SunLamp(direction, **output)
        if light.type == "AREA":
            if light.spread < math.pi - 1e-6:
                warnings.append(f"light {name!r}: its Spread ({math.degrees(light.spread):.4g}°) is ignored; "
                                "GreenFlux area lamps emit into the whole hemisphere (Lambertian)")
            return AreaLamp(position, direction, up=up, **_area_shape(light, m, scale_length), **output)
    except InputError as exc:  # core messages name the lamp
        raise ExportError(str(exc)) from None
    warnings.append(f"light {name!r} of type {light.type} is not supported and is skipped")
    return None


def _area_shape(light, m, scale_length) -> dict:
    """size= or radius= for AreaLamp, in metres: Blender's sizes times the object's X (width)
    and Y (height) scale and the unit scale."""
    sx = float(np.linalg.norm(m[:3, 0])) * scale_length
    sy = float(np.linalg.norm(m[:3, 1])) * scale_length
    square = light.shape in ("SQUARE", "DISK")
    width, height = light.size, light.size if square else light.size_y
    if light.shape in ("DISK", "ELLIPSE"):
        return {"radius": (0.5 * width * sx, 0.5 * height * sy)}
    return {"size": (width * sx, height * sy)}


def _spectrum(light, props, name, files):
    """The lamp's spectrum: a preset (None = equal energy over the traced range) or a CSV file."""
    if props is None:
        return None
    if props.spectrum_source == "FILE":
        return files.get(props.spectrum_file, f"light {name!r}", "spectrum", light.original.library)
    try:
        return lamp_spectrum(props.spectrum_preset or EQUAL_ENERGY)
    except InputError as exc:
        raise ExportError(f"light {name!r}: {exc}") from None
