"""Spectrum chart images (PNG files the Trace operator writes) as icons for the results panel.

The preview collection exists between register and unregister only; images are loaded on first
display and reloaded when the file changes (a new trace).
"""

import os

import bpy
import bpy.utils.previews

CHART_PROPERTY = "greenflux_chart"  # custom property of an object: path of its chart PNG

_previews = None
_loaded = {}  # absolute path -> (mtime_ns, key in _previews)


def register():
    global _previews
    _previews = bpy.utils.previews.new()


def unregister():
    global _previews
    if _previews is not None:
        bpy.utils.previews.remove(_previews)
    _previews = None
    _loaded.clear()


def is_open():
    """Whether the preview collection currently exists (between register and unregister)."""
    return _previews is not None


def chart_icon_id(obj):
    """The icon id of the object's chart image, or None when it has none, the file is missing
    or the add-on is not registered."""
    path = obj.get(CHART_PROPERTY) if obj is not None else None
    if _previews is None or not isinstance(path, str) or not path:
        return None
    full = bpy.path.abspath(path)
    try:
        mtime = os.stat(full).st_mtime_ns
    except OSError:
        return None
    known = _loaded.get(full)
    if known is None or known[0] != mtime:
        if known is not None:
            del _previews[known[1]]
        key = f"{full}@{mtime}"
        _previews.load(key, full, "IMAGE", force_reload=known is not None)
        _loaded[full] = (mtime, key)
    return _previews[_loaded[full][1]].icon_id
