"""The active object's spectrum chart as an icon for the results panel.

The chart is a packed Image datablock the trace made (bridge.charts), named by the object's
``greenflux_chart`` property; Blender's own ID previews draw it, so no preview collection or file
is involved. ``register``/``unregister`` only mark when the panel may ask for icons.
"""

import bpy

from ..bridge.charts import CHART_PROPERTY

_open = False


def register():
    global _open
    _open = True


def unregister():
    global _open
    _open = False


def is_open():
    """Whether chart icons are served (between register and unregister)."""
    return _open


def chart_icon_id(obj):
    """The icon id of the object's chart image, or None when it has none (never traced, cleared,
    or the image was deleted) or the add-on is not registered. Headless Blender has no icons:
    there the id is 0."""
    name = obj.get(CHART_PROPERTY) if obj is not None else None
    image = bpy.data.images.get(name) if _open and isinstance(name, str) and name else None
    if image is None:
        return None
    image.preview_ensure()
    return image.preview.icon_id
