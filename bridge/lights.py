"""Blender lights as core lamps, in world space and metres.

Distribution (``light.greenflux.distribution``): BLENDER keeps the light's own shape. Point →
PointLamp at the light's world position. Spot → SpotLamp along the light's -Z with half_angle =
spot_size / 2 and soft_edge = spot_blend · half_angle. Sun → SunLamp along -Z. Area → AreaLamp
facing -Z with its height along +Y: square (size × size), rectangle (size × size_y), disk
(radius size / 2), ellipse (radii size / 2, size_y / 2), the object's X and Y scale and the
scene's unit scale applied to the sizes. PRESET or FILE turn a point, spot or area light into a
PhotometricLamp (bridge.luminaires: nadir along the light's -Z, C0 along its +X); a sun keeps
its beam.

Output (``light.greenflux.power_mode``): BLENDER reads Blender's Power as radiant W (a sun's
Strength as W/m² normal to the beam), RADIANT uses ``power_w``, PHOTON ``photon_flux_umol_s``
(a sun's as µmol m⁻² s⁻¹). Irradiance is per area and is not rescaled by the unit scale. For
lamps other than suns also: LUMINOUS (lm), PPF (µmol/s, 400-700 nm), ELECTRICAL (W × µmol/J),
PRESET (the lamp preset's rating) and, for measured distributions, TABLE (the file's absolute
candela); for Blender's own shapes these are converted to radiant W over the light's spectrum
(core.light.lamp_output).

Spectrum (``spectrum_source``): PRESET (named spectra; equal energy by default), FILE (CSV) or
LAMP (the lamp preset's).
"""

from __future__ import annotations

import math

import numpy as np

from ..core.errors import InputError
from ..core.light.lamp_output import radiant_power_w
from ..core.light.lamps import AreaLamp, Lamp, PointLamp, SpotLamp, SunLamp
from ..core.spectra.spectrum import Spectrum
from ..core.spectra.spectrum_presets import EQUAL_ENERGY, lamp_spectrum
from . import ExportError, typed
from .luminaires import luminaire_preset, photometric_lamp, photometry_of

_OUTPUT = {  # power_mode -> (where the value is read, core keyword, what the user calls it)
    "BLENDER": (lambda light, props: light.energy, "power", "Blender Power"),
    "RADIANT": (lambda light, props: props.power_w, "power", "Power (W)"),
    "PHOTON": (lambda light, props: props.photon_flux_umol_s, "photon_flux_umol_s", "Photon Flux"),
    "LUMINOUS": (lambda light, props: props.luminous_flux_lm, "luminous_flux_lm", "Luminous Flux"),
    "PPF": (lambda light, props: props.ppf_umol_s, "ppf_umol_s", "PPF"),
    "ELECTRICAL": (lambda light, props: props.electrical_w, "electrical_w", "Electrical Power"),
}
# a lamp preset's rating, in the order it is preferred: metadata keys -> PhotometricLamp keywords
RATINGS = (("ppf_umol_s",), ("electrical_w", "efficacy_umol_j"), ("luminous_flux_lm",), ("power_w",))


def preset_rating(preset) -> dict:
    """The output a lamp preset states (PPF, else electrical W × efficacy, else lumens, else
    radiant W), as PhotometricLamp keywords; empty when it states none (the table's own flux)."""
    metadata = dict(getattr(preset, "metadata", None) or {})
    for keys in RATINGS:
        if all(isinstance(metadata.get(k), (int, float)) for k in keys):
            return {("power" if k == "power_w" else k): float(metadata[k]) for k in keys}
    return {}


def stated_output(light, props, name, preset) -> tuple[dict, str]:
    """(output keywords as PhotometricLamp takes them, what the user calls it); ``{}`` means the
    candela table's own flux. ExportError for a negative figure."""
    mode = props.power_mode if props is not None else "BLENDER"
    if mode == "TABLE":
        return {}, "Candela table"
    if mode == "PRESET":
        return preset_rating(preset), "Lamp rating"
    read, keyword, label = _OUTPUT[mode]
    if light.type == "SUN" and mode == "BLENDER":
        label = "Blender Strength"
    output = {keyword: typed(read(light, props))}
    if mode == "ELECTRICAL":
        output["efficacy_umol_j"] = typed(props.efficacy_umol_j)
    for key, value in output.items():
        if value < 0.0:
            raise ExportError(f"light {name!r}: {label if key == keyword else 'Efficacy'} is negative ({value:g})")
    return output, label


def lamp_from_light(obj, matrix, name, scale_length, files, grid, warnings, photometry_files=None) -> Lamp | None:
    """The core lamp of the evaluated light object ``obj`` placed by ``matrix`` (4 × 4 world, in
    Blender units), or None (with a warning) when it emits nothing into the traced ``grid``.
    ``name`` names the lamp; ``files`` and ``photometry_files`` read each spectrum and
    photometric file once per export."""
    light = obj.data  # evaluated: animated and driven Blender values of this frame
    # GreenFlux settings from the original: the evaluated copy is not refreshed when only
    # add-on properties change.
    props = getattr(light.original, "greenflux", None)
    owner = f"light {name!r}"
    measured = props is not None and props.distribution != "BLENDER" and light.type != "SUN"
    if props is not None and props.distribution != "BLENDER" and light.type == "SUN":
        warnings.append(f"{owner}: a sun keeps its parallel beam; its measured distribution is not used")
    needs_preset = props is not None and (props.spectrum_source == "LAMP" or props.power_mode == "PRESET"
                                          or (measured and props.distribution == "PRESET"))
    preset = luminaire_preset(props.lamp_preset, owner) if needs_preset else None
    output, label = stated_output(light, props, name, preset)
    if any(value == 0.0 for value in output.values()):
        warnings.append(f"light {name!r} has zero {label} and is skipped")
        return None
    spectrum = _spectrum(light, props, name, files, preset)
    if spectrum is not None and not grid.bucket_integrals(spectrum).sum() > 0.0:
        warnings.append(f"light {name!r}: its spectrum {spectrum.name!r} ({spectrum.wavelengths_nm[0]:g}-"
                        f"{spectrum.wavelengths_nm[-1]:g} nm) emits nothing in the traced range "
                        f"{grid.start_nm:g}-{grid.end_nm:g} nm; it is skipped")
        return None
    if measured:
        photometry = photometry_of(props, owner, photometry_files, light.original.library)
        return photometric_lamp(photometry, matrix, name, scale_length, spectrum, output, warnings)
    try:
        return _blender_shape(light, np.asarray(matrix, dtype=np.float64), name, scale_length, spectrum,
                              _simple_output(light, name, output, label, spectrum, grid), warnings)
    except InputError as exc:  # core messages name the lamp
        raise ExportError(str(exc)) from None


def _simple_output(light, name, output, label, spectrum, grid) -> dict:
    """``power=`` or ``photon_flux_umol_s=`` for the core's simple lamps: other outputs are
    converted to radiant W over the lamp's spectrum (equal energy: over the traced range)."""
    if set(output) <= {"power", "photon_flux_umol_s"} and output:
        return output
    if light.type == "SUN":
        raise ExportError(f"light {name!r}: a sun's output is Blender Strength, Radiant (W/m²) or Photon Flux "
                          f"(µmol m⁻² s⁻¹), not {label}")
    if not output:
        raise ExportError(f"light {name!r}: {label} output needs a measured distribution (a lamp preset or an "
                          "IES / LDT file)")
    spd = spectrum if spectrum is not None else Spectrum([grid.start_nm, grid.end_nm], [1.0, 1.0], name="equal energy")
    try:
        return {"power": radiant_power_w(spd, name, **output)}
    except InputError as exc:
        raise ExportError(str(exc)) from None


def _blender_shape(light, m, name, scale_length, spectrum, output, warnings) -> Lamp | None:
    output = dict(output, spectrum=spectrum, name=name)
    position = m[:3, 3] * scale_length
    direction, up = -m[:3, 2], m[:3, 1]
    if light.type == "POINT":
        return PointLamp(position, **output)
    if light.type == "SPOT":
        half_angle = typed(math.degrees(light.spot_size) / 2.0)  # 60° spot: 30°, not 29.999999
        soft_edge = min(typed(light.spot_blend) * half_angle, half_angle)
        return SpotLamp(position, direction, half_angle, soft_edge=soft_edge, **output)
    if light.type == "SUN":
        if "power" in output:
            output["irradiance"] = output.pop("power")
        return SunLamp(direction, **output)
    if light.type == "AREA":
        if light.spread < math.pi - 1e-6:
            warnings.append(f"light {name!r}: its Spread ({math.degrees(light.spread):.4g}°) is ignored; "
                            "GreenFlux area lamps emit into the whole hemisphere (Lambertian)")
        return AreaLamp(position, direction, up=up, **_area_shape(light, m, scale_length), **output)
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


def _spectrum(light, props, name, files, preset):
    """The lamp's spectrum: a preset (None = equal energy over the traced range), a CSV file, or
    the lamp preset's."""
    if props is None:
        return None
    if props.spectrum_source == "FILE":
        return files.get(props.spectrum_file, f"light {name!r}", "spectrum", light.original.library)
    if props.spectrum_source == "LAMP":
        return preset.spectrum
    try:
        return lamp_spectrum(props.spectrum_preset or EQUAL_ENERGY)
    except InputError as exc:
        raise ExportError(f"light {name!r}: {exc}") from None
