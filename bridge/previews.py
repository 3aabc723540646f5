"""Previews of a light's distribution and a leaf material's optics, made when their settings change.

The property update callbacks (properties.py) call :func:`refresh_distribution` and
:func:`refresh_optics`; the Refresh Previews operator and the load handler call
:func:`refresh_all`. A preview is a packed Image datablock (saved with the .blend, as the result
charts of bridge.charts are) named by the ID's custom property ``greenflux_preview``; a light's
distribution is also remembered as viewport lines (core.light.distribution_views), keyed by its source.
Nothing here runs in a panel's ``draw()``.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import bpy

from ..core.errors import InputError
from . import ExportError
from ..core.light.distribution_views import cached_lines, remember_lines, write_polar_chart
from .luminaires import PhotometryFiles, photometry_of
from .optics import leaf_optics, optics_title, write_optics_chart

PREVIEW_PROPERTY = "greenflux_preview"      # custom property of a light or material: its preview image
PREVIEW_OWNER = "greenflux_preview_of"      # custom property of a preview image: what it shows
PREFIXES = {"LIGHT": "GreenFlux distribution: ", "MATERIAL": "GreenFlux optics: "}


def distribution_key(light):
    """What a light's distribution comes from, as a key of the viewport lines: ("PRESET", name)
    or ("FILE", absolute path); None for Blender's own shape."""
    props = getattr(light, "greenflux", None)
    if props is None or props.distribution == "BLENDER":
        return None
    if props.distribution == "PRESET":
        return ("PRESET", props.lamp_preset)
    return ("FILE", bpy.path.abspath(props.photometry_file, library=light.library))


def preview_image(id_block):
    """The ID's preview image, or None."""
    name = id_block.get(PREVIEW_PROPERTY) if id_block is not None else None
    return bpy.data.images.get(name) if isinstance(name, str) and name else None


def _users_of(image_name):
    return [i for i in (*bpy.data.lights, *bpy.data.materials) if i.get(PREVIEW_PROPERTY) == image_name]


def remove_preview(id_block):
    """Drop the ID's preview (the image too, unless another light or material shows it)."""
    image = preview_image(id_block)
    if PREVIEW_PROPERTY in id_block:
        del id_block[PREVIEW_PROPERTY]
    if image is not None and image.get(PREVIEW_OWNER) is not None and not _users_of(image.name):
        bpy.data.images.remove(image)


def _attach(id_block, kind, draw):
    """Draw a PNG with ``draw(path)`` into a temporary folder and pack it as the ID's preview."""
    with tempfile.TemporaryDirectory(prefix="greenflux-preview-") as folder:
        path = draw(Path(folder) / "preview.png")
        image = bpy.data.images.load(str(path))
        image.pack()
    remove_preview(id_block)
    image.name = PREFIXES[kind] + id_block.name
    image.filepath_raw = f"//greenflux_previews/{bpy.path.clean_name(image.name)}.png"
    image.use_fake_user = True  # nothing else uses it: without this it is not saved
    image[PREVIEW_OWNER] = id_block.name
    id_block[PREVIEW_PROPERTY] = image.name
    return image


def refresh_distribution(light, chart=True):
    """Read the light's distribution; remember its viewport lines and (with ``chart``) draw its
    polar curves as the light's preview and state a source that cannot be read in
    ``light.greenflux.distribution_problem``. Without ``chart`` nothing in the .blend changes."""
    props, key = light.greenflux, distribution_key(light)
    write = chart and light.library is None
    photometry, problem = None, ""
    if key is not None:
        try:
            photometry = photometry_of(props, f"light {light.name!r}", PhotometryFiles(), light.library)
        except ExportError as exc:
            problem = str(exc)
    if photometry is not None:
        remember_lines(key, photometry)
    if not write:
        return
    props.distribution_problem = problem
    if photometry is None:
        remove_preview(light)
    else:
        title = photometry.name
        if key[0] == "PRESET":  # the preset's menu label, not its file name (core/preset_labels.py)
            from .luminaires import luminaire_preset_labels
            title = luminaire_preset_labels().get(key[1], (title, ""))[0]
        _attach(light, "LIGHT", lambda path: write_polar_chart(path, photometry, title))


def distribution_changed(light):
    """Update callback of ``distribution``: a lamp preset brings its spectrum and rating along
    (the user may change them afterwards)."""
    props = light.greenflux
    if props.distribution == "PRESET" and props.lamp_preset:
        props.spectrum_source, props.power_mode = "LAMP", "PRESET"
    refresh_distribution(light)


def refresh_optics(material):
    """Draw a leaf material's R/T/A curves as its preview, or drop the preview for other sources."""
    props = material.greenflux
    if material.library is not None:
        return
    if props.source not in ("LEAF", "PROSPECT"):
        remove_preview(material)
        return
    try:
        optics = leaf_optics(props, f"material {material.name!r}")
    except InputError:
        remove_preview(material)  # the panel states the problem
        return
    _attach(material, "MATERIAL", lambda path: write_optics_chart(path, optics, optics_title(props)))


def refresh_all(charts=False):
    """Remember the viewport lines of every light with a measured distribution (after a file is
    loaded: only the previews were saved, and the file is left unchanged); with ``charts`` also
    redraw every light's and leaf material's preview."""
    for light in bpy.data.lights:
        key = distribution_key(light)
        if charts or (key is not None and cached_lines(key) is None):
            refresh_distribution(light, chart=charts)
    if charts:
        for material in bpy.data.materials:
            refresh_optics(material)
