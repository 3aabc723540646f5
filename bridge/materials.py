"""Blender materials (and spectrum files) as core materials.

A face without a material, or with one whose GreenFlux settings were never touched, gets the
documented default: grey, reflectance 0.5, no transmission, both sides alike (the values the
material panel states). One core material is made per Blender material and export. Leaf
materials (LEAF: a leaf preset; PROSPECT: PROSPECT-D traits) take their spectral reflectance
and transmittance from bridge.optics, on both sides unless the back side is set to grey.
"""

from __future__ import annotations

import bpy

from ..core.errors import InputError
from ..core.optics.material import Material
from ..core.spectra.spectrum_io import read_spectrum_csv
from ..core.spectra.spectrum_presets import reflectance as reflectance_preset
from . import ExportError, typed
from .optics import leaf_optics

DEFAULT_MATERIAL = Material("default grey", reflectance=0.5, transmittance=0.0)


class SpectrumFiles:
    """Reads each spectrum CSV once per export; errors name the file and who uses it."""

    def __init__(self):
        self._cache = {}

    def get(self, path, owner, what, library=None):
        """The spectrum in ``path`` (Blender-relative paths resolved against the .blend, or the
        library file ``owner`` comes from). ``owner``/``what`` name the user in errors,
        e.g. "material 'leaf'", "reflectance"."""
        if not path:
            raise ExportError(f"{owner}: {what} is set to a CSV file but no file is chosen")
        full = bpy.path.abspath(path, library=library)
        if full not in self._cache:
            try:
                self._cache[full] = read_spectrum_csv(full)
            except InputError as exc:
                raise ExportError(f"{owner}, {what}: {exc}") from None
        return self._cache[full]


class MaterialCache:
    """Core materials of Blender materials, one per material (keyed by the original datablock)."""

    def __init__(self, files: SpectrumFiles, grid):
        self._files, self._grid = files, grid
        self._cache = {}

    @staticmethod
    def set_up(bl_material) -> bool:
        """Whether ``bl_material`` has any GreenFlux setting of its own (else it traces as the
        documented default, which the export warns about)."""
        props = getattr(getattr(bl_material, "original", None), "greenflux", None)
        return props is not None and any(props.is_property_set(name) for name in props.bl_rna.properties.keys()
                                         if name != "rna_type")

    def get(self, bl_material) -> Material:
        if bl_material is None:
            return DEFAULT_MATERIAL
        original = bl_material.original
        key = original.as_pointer()
        if key not in self._cache:
            self._cache[key] = self._convert(original)
        return self._cache[key]

    def _convert(self, original) -> Material:
        owner = f"material {original.name!r}"
        # GreenFlux settings from the original: the evaluated copy is not refreshed when only
        # add-on properties change (the depsgraph is not tagged for them).
        props = getattr(original, "greenflux", None)
        if props is None:  # GreenFlux not registered on Material: nothing set, so the default
            return DEFAULT_MATERIAL
        reflectance, transmittance = typed(props.reflectance), typed(props.transmittance)
        if props.source == "PRESET":
            try:
                reflectance = reflectance_preset(props.reflectance_preset)
            except InputError as exc:
                raise ExportError(f"{owner}: {exc}") from None
        elif props.source in ("LEAF", "PROSPECT"):
            try:
                optics = leaf_optics(props, owner)
            except InputError as exc:
                raise ExportError(str(exc)) from None
            reflectance = optics.reflectance_spectrum(f"{original.name} reflectance")
            transmittance = optics.transmittance_spectrum(f"{original.name} transmittance")
        elif props.source == "FILE":
            library = original.library
            reflectance = self._files.get(props.reflectance_file, owner, "reflectance", library)
            if props.transmittance_file:
                transmittance = self._files.get(props.transmittance_file, owner, "transmittance", library)
        back = {}
        if props.back == "GREY":
            back = dict(reflectance_back=typed(props.reflectance_back),
                        transmittance_back=typed(props.transmittance_back))
        try:
            material = Material(original.name, reflectance, transmittance, **back)
            # Spectra are only judged against a grid: judge them now, so that R + T > 1 is
            # reported at export, naming the material, rather than in the middle of a trace.
            material.bucket_optics(self._grid)
        except InputError as exc:
            raise ExportError(str(exc)) from None
        return material
