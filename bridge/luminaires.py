"""Blender lights with a measured distribution: photometry from the lamp library or an IES/LDT file.

A point, spot or area light whose ``light.greenflux.distribution`` is PRESET or FILE becomes a
core :class:`~greenflux.core.light.photometric_lamp.PhotometricLamp` at the light's world position,
turned by the rotation of its world matrix (scale, and any shear, removed). Blender lights shine
along their local −Z, so the luminaire's nadir (γ = 0, photometric −z) is the light's local −Z
axis; C0 (photometric +x) is the light's local +X and C90 its local +Y. An unrotated light thus
hangs facing straight down with C0 along world +X. The measured distribution replaces Blender's
own shape: a spot's cone and an area light's size are not used (the luminaire is point-like, as
photometric data describe it from far enough away).

A light mirrored by a negative scale cannot mirror its distribution: its C0 is then taken along
the reflected local −X, which keeps the frame a rotation, and a warning says so.
"""

from __future__ import annotations

import numpy as np

from ..core.errors import InputError
from ..core.light.photometric_lamp import PhotometricLamp
from ..core.light.photometry_files import read_photometry
from . import ExportError


def luminaire_preset_labels() -> dict[str, tuple[str, str]]:
    """Name → (label, description) of the lamp library's luminaires, for menus (none while the
    library is missing or unreadable)."""
    try:
        from ..core.light.lamp_presets import lamp_preset_labels
        return lamp_preset_labels(kind="luminaire")
    except (ImportError, InputError):
        return {}


def luminaire_preset(name, owner):
    """The lamp preset ``name``; ExportError naming ``owner`` (e.g. "light 'Lamp'") otherwise."""
    try:
        from ..core.light.lamp_presets import lamp_preset
    except ImportError:
        raise ExportError(f"{owner}: the GreenFlux lamp library (core.light.lamp_presets) is not installed") from None
    if not name:
        raise ExportError(f"{owner}: uses a lamp preset but none is chosen")
    try:
        return lamp_preset(name)
    except (InputError, KeyError) as exc:
        raise ExportError(f"{owner}: lamp preset {name!r}: {exc}") from None


class PhotometryFiles:
    """Reads each photometric file once per export; errors name the light and the file (the
    core's own messages name the file and line)."""

    def __init__(self):
        self._cache = {}

    def get(self, path, owner, library=None):
        """The Photometry in ``path`` (a "//" path is relative to the .blend, or to the library
        file the light comes from)."""
        import bpy

        full_path = bpy.path.abspath(path, library=library)
        if full_path not in self._cache:
            try:
                self._cache[full_path] = read_photometry(full_path)
            except InputError as exc:
                raise ExportError(f"{owner}: photometry file {full_path!r}: {_without_path(exc, full_path)}") from None
        return self._cache[full_path]


def _without_path(exc, path):
    """The core's message without its leading repetition of the file name."""
    text, quoted = str(exc), repr(str(path))
    return text[len(quoted):].lstrip(" :") if text.startswith(quoted) else text


def photometry_of(props, owner, files, library=None):
    """The Photometry of a light's settings: its lamp preset's, or its file's."""
    if props.distribution == "PRESET":
        return luminaire_preset(props.lamp_preset, owner).photometry
    if not props.photometry_file:
        raise ExportError(f"{owner}: its distribution is an IES / LDT file but no file is chosen")
    return files.get(props.photometry_file, owner, library)


def rotation_of(matrix, name, warnings) -> np.ndarray:
    """The rotation of a 4 × 4 world matrix: the nearest orthonormal frame (polar decomposition,
    so scale and shear go), made proper if the matrix mirrors (module docstring)."""
    linear = np.asarray(matrix, dtype=np.float64)[:3, :3]
    u, _, vt = np.linalg.svd(linear)
    rotation = u @ vt
    if np.linalg.det(rotation) < 0.0:
        warnings.append(f"light {name!r} is mirrored by a negative scale: its distribution is not mirrored "
                        "(C0 is taken along its reflected -X axis)")
        rotation[:, 0] = -rotation[:, 0]
    return rotation


def photometric_lamp(photometry, matrix, name, scale_length, spectrum, output, warnings) -> PhotometricLamp:
    """The PhotometricLamp of a light at its world ``matrix`` (Blender units × ``scale_length``
    = metres) with ``output`` (PhotometricLamp keywords; empty: the table's own flux)."""
    m = np.asarray(matrix, dtype=np.float64)
    try:
        return PhotometricLamp(photometry, m[:3, 3] * scale_length, rotation_of(m, name, warnings),
                               spectrum=spectrum, name=name, **output)
    except InputError as exc:  # the core's messages name the lamp
        raise ExportError(str(exc)) from None
