"""Spectrum charts of a trace, packed into the .blend as images: one per measured object.

Drawing and packing only; bridge.results.store_results decides when (it writes the whole result
back). The results panel shows the active object's chart: ``obj["greenflux_chart"]`` names an
Image datablock, never a file, and the PNG is packed, so the chart is saved with the .blend and
travels with it. :func:`render_charts` draws the PNGs (core.results.report_files.write_chart) into
a folder the caller owns and removes; :func:`attach_charts` loads, packs and names them. An
instanced object gets its instance's chart only when it is instanced once: with several instances
no one chart is the object's (its totals are summed in the panel).
"""

from __future__ import annotations

from pathlib import Path

from ..core.errors import GreenFluxError
from ..core.results.report_files import chart_file_names, write_chart

CHART_PROPERTY = "greenflux_chart"   # custom property of an object: name of its chart image
OWNER_PROPERTY = "greenflux_chart_of"  # custom property of a chart image: the object it shows
IMAGE_PREFIX = "GreenFlux chart: "


def chart_image_name(object_name: str) -> str:
    return IMAGE_PREFIX + object_name


def chart_owners(entries) -> dict[str, str]:
    """``{object name: result name}`` of the objects that get a chart, from the result's entries
    ``(result name, object name, is_instance)``: an object's own entry, else its only instance."""
    own, instanced = {}, {}
    for name, object_name, is_instance in entries:
        (instanced if is_instance else own).setdefault(object_name, []).append(name)
    owners = {obj: names[0] for obj, names in instanced.items() if len(names) == 1}
    owners.update((obj, names[0]) for obj, names in own.items())
    return owners


def _chartable_object(object_name):
    import bpy

    obj = bpy.data.objects.get(object_name)
    # linked objects cannot take a custom property
    return obj if obj is not None and obj.is_editable else None


def render_charts(folder, result, entries, files=None) -> list[tuple[str, Path]]:
    """Draw the chart PNG of every object that gets one (:func:`chart_owners`) into ``folder``;
    returns ``[(object name, PNG path)]``. ``files`` (result name → PNG file name, as the results
    document's "chart") names the files, else they are named after the objects. Touches nothing
    in the .blend."""
    owners = {obj: name for obj, name in chart_owners(entries).items() if _chartable_object(obj) is not None}
    if files is None:
        files = chart_file_names(owners)  # object names can hold characters no file system takes
    else:
        files = {obj: files[name] for obj, name in owners.items()}
    charts = []
    for obj, name in owners.items():
        try:
            charts.append((obj, write_chart(Path(folder) / files[obj], result, name, obj)))
        except OSError as exc:
            raise GreenFluxError(f"the spectrum chart of object {obj!r} could not be written to {folder}: {exc}") \
                from exc
    return charts


def remove_chart(obj):
    """Remove the object's chart image (only one GreenFlux made) and its ``greenflux_chart``."""
    import bpy

    name = obj.get(CHART_PROPERTY)
    image = bpy.data.images.get(name) if isinstance(name, str) else None
    if image is not None and image.get(OWNER_PROPERTY) is not None:
        bpy.data.images.remove(image)
    if CHART_PROPERTY in obj:
        del obj[CHART_PROPERTY]


def remove_charts(object_names):
    """Remove the charts of the named objects, and chart images whose object is gone."""
    import bpy

    names = set(object_names)
    for name in names:
        obj = bpy.data.objects.get(name)
        if obj is not None and obj.is_editable:
            remove_chart(obj)
    for image in list(bpy.data.images):
        owner = image.get(OWNER_PROPERTY)
        if owner is not None and image.library is None and (owner in names or owner not in bpy.data.objects):
            bpy.data.images.remove(image)


def attach_charts(charts):
    """Load each ``(object name, PNG path)`` of :func:`render_charts` as a packed image named
    "GreenFlux chart: <object>", replacing the object's previous chart; the PNG may be deleted
    afterwards. Returns the images."""
    import bpy

    images = []
    for object_name, path in charts:
        obj = bpy.data.objects[object_name]
        remove_chart(obj)
        image = bpy.data.images.load(str(path))
        image.pack()
        image.name = chart_image_name(obj.name)
        # where "Unpack" writes it, beside the .blend, rather than the removed temporary file
        image.filepath_raw = f"//greenflux_charts/{Path(path).name}"
        image.use_fake_user = True  # nothing else uses it: without this it is not saved
        image[OWNER_PROPERTY] = obj.name
        obj[CHART_PROPERTY] = image.name
        images.append(image)
    return images
