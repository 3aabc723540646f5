"""GreenFlux settings stored in the .blend: one property group per ID type.

``scene.greenflux`` (light model), ``material.greenflux`` (spectral optics), ``light.greenflux``
(spectrum and output), ``object.greenflux`` (what to measure). Defaults are what an object or light
without GreenFlux settings gets (stated in the panels): grey reflectance 0.5, no transmission,
equal-energy spectrum, Blender's own light power read as radiant watts, measured per object.
"""

import bpy
from bpy.props import (BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty,
                       StringProperty)

from .registry import register_classes, unregister_classes

DISPLAY_ATTRIBUTES = (
    ("greenflux_absorbed", "Absorbed power", "Absorbed power per face, W"),
    ("greenflux_absorbed_density", "Absorbed irradiance", "Absorbed power per area, W/m²"),
    ("greenflux_ppfd_absorbed", "Absorbed PPFD", "Absorbed PAR photon flux density, µmol m⁻² s⁻¹"),
)


_ENUM_ITEMS: dict[str, list] = {}  # Blender needs Python to keep dynamic enum strings alive


def _lamp_presets(self, context):
    if "lamp" not in _ENUM_ITEMS:
        from .core.spectrum_presets import lamp_spectrum_names
        _ENUM_ITEMS["lamp"] = [(n, n, "") for n in lamp_spectrum_names()]
    return _ENUM_ITEMS["lamp"]


def _reflectance_presets(self, context):
    if "reflectance" not in _ENUM_ITEMS:
        from .core.spectrum_presets import reflectance_names
        _ENUM_ITEMS["reflectance"] = [(n, n, "ColorChecker patch (N. Ohta, via colour-science)")
                                      for n in reflectance_names()]
    return _ENUM_ITEMS["reflectance"]


class GreenFluxSceneSettings(bpy.types.PropertyGroup):
    photons: IntProperty(name="Photons", default=1_000_000, min=1_000,
                         description="Photons emitted in total (with a target error: at most)")
    use_target_error: BoolProperty(name="Target Error", default=False,
                                   description="Trace until the objects' relative standard error reaches the "
                                               "target (or the time limit, or the photons as an upper bound)")
    target_error: FloatProperty(name="Target Error", default=0.01, min=1e-5, max=1.0, soft_max=0.2, step=0.1,
                                precision=4,
                                description="Relative 1-sigma error of every object's absorbed total "
                                            "(objects absorbing under 0.1 % of the total excepted); 0.01 = 1 %")
    time_limit_s: FloatProperty(name="Time Limit", default=0.0, min=0.0,
                                description="Stop after this many seconds whatever the error (0: no limit)")
    max_depth: IntProperty(name="Max Depth", default=10, min=1, max=10_000,
                           description="Surface interactions per photon; the rest is cut by depth")
    cutoff: EnumProperty(name="Cut-off", default="NONE", items=(
        ("NONE", "Depth only", "Photons end when absorbed, escaped or at max depth"),
        ("MIN_POWER", "Minimum power", "Cut photons below a fraction of their initial power (biased)"),
        ("ROULETTE", "Russian roulette", "Play roulette below a fraction of the initial power (unbiased)")))
    min_power: FloatProperty(name="Minimum Power", default=0.001, min=0.0, max=0.999, precision=4,
                             description="Fraction of a photon's initial power")
    roulette_threshold: FloatProperty(name="Roulette Threshold", default=0.01, min=0.0, max=0.999, precision=4,
                                      description="Fraction of a photon's initial power")
    seed: IntProperty(name="Seed", default=1, min=0)
    stratified: BoolProperty(name="Stratified Emission", default=True,
                             description="Emit from a randomly shifted Sobol' sequence: unbiased, less noise in direct light")
    batches: IntProperty(name="Batches", default=16, min=2, max=4096,
                         description="Independent batches the standard errors are estimated from")
    wavelength_min_nm: FloatProperty(name="From", default=300.0, min=1.0, max=5000.0, unit="NONE",
                                     description="Shortest traced wavelength, nm")
    wavelength_max_nm: FloatProperty(name="To", default=800.0, min=2.0, max=5000.0,
                                     description="Longest traced wavelength, nm")
    bucket_width_nm: FloatProperty(name="Bucket Width", default=5.0, min=1.0, max=100.0,
                                   description="Width of each spectral bucket, nm")
    spectral: EnumProperty(name="Spectral", default="AUTO", items=(
        ("AUTO", "Auto", "Grey scenes: exact per-lamp channels; otherwise full spectrum per photon"),
        ("FULL", "Full spectrum", "Every photon carries every bucket: best per-bucket spectra"),
        ("SAMPLED", "Sampled", "One bucket per photon: fastest for totals and PPFD")))
    scope: EnumProperty(name="Trace", default="VISIBLE", items=(
        ("VISIBLE", "Visible objects", "Every visible mesh object in the view layer"),
        ("COLLECTION", "Collection", "Only the objects in one collection (and its children)")))
    collection: PointerProperty(name="Collection", type=bpy.types.Collection)
    display_attribute: EnumProperty(name="Show", items=DISPLAY_ATTRIBUTES, default="greenflux_absorbed_density")
    result_json: StringProperty(name="Result", default="", options={"HIDDEN"},
                                description="Last trace's figures (JSON), saved with the .blend")
    result_partial: BoolProperty(name="Partial Result", default=False, options={"HIDDEN"})


class GreenFluxMaterialSettings(bpy.types.PropertyGroup):
    source: EnumProperty(name="Optics", default="GREY", items=(
        ("GREY", "Grey", "Constant reflectance and transmittance"),
        ("PRESET", "Preset", "A measured reflectance spectrum"),
        ("FILE", "CSV File", "Spectra from 'wavelength_nm, value' CSV files")))
    reflectance: FloatProperty(name="Reflectance", default=0.5, min=0.0, max=1.0, subtype="FACTOR")
    transmittance: FloatProperty(name="Transmittance", default=0.0, min=0.0, max=1.0, subtype="FACTOR")
    reflectance_preset: EnumProperty(name="Reflectance Preset", items=_reflectance_presets)
    reflectance_file: StringProperty(name="Reflectance CSV", subtype="FILE_PATH", options={"PATH_SUPPORTS_BLEND_RELATIVE"})
    transmittance_file: StringProperty(name="Transmittance CSV", subtype="FILE_PATH",
                                       options={"PATH_SUPPORTS_BLEND_RELATIVE"}, description="Empty: use the grey transmittance")
    back: EnumProperty(name="Back Side", default="SAME", items=(
        ("SAME", "Same as front", "Both sides have the front optics"),
        ("GREY", "Grey", "The back side has its own constant reflectance and transmittance")))
    reflectance_back: FloatProperty(name="Back Reflectance", default=0.5, min=0.0, max=1.0, subtype="FACTOR")
    transmittance_back: FloatProperty(name="Back Transmittance", default=0.0, min=0.0, max=1.0, subtype="FACTOR")


class GreenFluxLightSettings(bpy.types.PropertyGroup):
    spectrum_source: EnumProperty(name="Spectrum", default="PRESET", items=(
        ("PRESET", "Preset", "A named spectrum (equal energy, CIE illuminants, measured lamps)"),
        ("FILE", "CSV File", "A 'wavelength_nm, value' CSV file")))
    spectrum_preset: EnumProperty(name="Spectrum Preset", items=_lamp_presets)
    spectrum_file: StringProperty(name="Spectrum CSV", subtype="FILE_PATH", options={"PATH_SUPPORTS_BLEND_RELATIVE"})
    power_mode: EnumProperty(name="Output", default="BLENDER", items=(
        ("BLENDER", "Blender power", "Blender's light Power (sun: Strength) read as radiant W (sun: W/m²)"),
        ("RADIANT", "Radiant power", "Radiant power in W (sun: irradiance in W/m²), overriding Blender's"),
        ("PHOTON", "Photon flux", "Photon flux in µmol/s (sun: µmol m⁻² s⁻¹), overriding Blender's")))
    power_w: FloatProperty(name="Power (W)", default=100.0, min=0.0,
                           description="Radiant power over the whole spectrum, W (sun: W/m² normal to the beam)")
    photon_flux_umol_s: FloatProperty(name="Photon Flux (µmol/s)", default=100.0, min=0.0,
                                      description="Photon flux over the whole spectrum (sun: µmol m⁻² s⁻¹)")


class GreenFluxObjectSettings(bpy.types.PropertyGroup):
    measure: EnumProperty(name="Measure", default="OBJECT", items=(
        ("FACE", "Per face", "Absorbed power per face (face attributes) and per object"),
        ("OBJECT", "Per object", "Absorbed power of the whole object only"),
        ("NONE", "Not at all", "The object blocks and scatters light but nothing is reported for it")))


classes = (GreenFluxSceneSettings, GreenFluxMaterialSettings, GreenFluxLightSettings, GreenFluxObjectSettings)
_OWNERS = ((bpy.types.Scene, GreenFluxSceneSettings), (bpy.types.Material, GreenFluxMaterialSettings),
           (bpy.types.Light, GreenFluxLightSettings), (bpy.types.Object, GreenFluxObjectSettings))


def register():
    register_classes(classes)
    for owner, group in _OWNERS:
        owner.greenflux = PointerProperty(type=group)


def unregister():
    for owner, _ in reversed(_OWNERS):
        del owner.greenflux
    unregister_classes(classes)
