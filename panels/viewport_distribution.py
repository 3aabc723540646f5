"""Measured light distributions drawn in the 3D viewport, as lines after the GPUFlux paper's Figure 4.

A ``SpaceView3D`` draw handler (added in :func:`register`, removed in :func:`unregister`) draws,
for every visible point, spot or area light with a measured distribution, the photometric solid
of core.light.distribution_views: spokes as long as the intensity in their direction and their outline,
``light.greenflux.distribution_size`` long towards the brightest direction, turned and placed as
the trace places the luminaire (nadir along the light's -Z, C0 along its +X). The lines are the
ones bridge.previews remembered when the distribution changed or the file was loaded (a load_post
handler); the draw handler only looks them up and places them. ``scene.greenflux.show_distributions``
switches the drawing off.
"""

import bpy

from ..core.light.distribution_views import cached_lines, forget_lines, placed_segments
from ..bridge.previews import distribution_key, refresh_all

LINE_COLOUR = (1.0, 0.78, 0.2, 0.9)
LINE_WIDTH_PX = 1.5
_handle = None


def light_points(context):
    """World points (2n, 3) of the lines of every visible light with a measured distribution
    whose lines are remembered; None when there are none."""
    import numpy as np

    props = getattr(context.scene, "greenflux", None)
    if props is None or not props.show_distributions:
        return None
    parts = []
    for obj in context.visible_objects:
        if obj.type != "LIGHT" or obj.data.type == "SUN":
            continue
        segments = cached_lines(distribution_key(obj.data))
        if segments is not None and obj.data.greenflux.distribution_size > 0.0:
            parts.append(placed_segments(segments, obj.matrix_world, obj.data.greenflux.distribution_size))
    return np.concatenate(parts) if parts else None


def draw_distributions():
    """The draw handler: one LINES batch of :func:`light_points` in the viewport's colour state."""
    points = light_points(bpy.context)
    if points is None:
        return
    import gpu
    from gpu_extras.batch import batch_for_shader

    shader = gpu.shader.from_builtin("POLYLINE_UNIFORM_COLOR")
    batch = batch_for_shader(shader, "LINES", {"pos": points})
    gpu.state.blend_set("ALPHA")
    shader.uniform_float("viewportSize", gpu.state.viewport_get()[2:])
    shader.uniform_float("lineWidth", LINE_WIDTH_PX)
    shader.uniform_float("color", LINE_COLOUR)
    batch.draw(shader)
    gpu.state.blend_set("NONE")


@bpy.app.handlers.persistent
def remember_after_load(*_):
    """load_post: remember the lines of the loaded file's lights (their previews were saved)."""
    refresh_all()


def is_registered() -> bool:
    return _handle is not None


def register():
    global _handle
    _handle = bpy.types.SpaceView3D.draw_handler_add(draw_distributions, (), "WINDOW", "POST_VIEW")
    bpy.app.handlers.load_post.append(remember_after_load)


def unregister():
    global _handle
    if remember_after_load in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.remove(remember_after_load)
    if _handle is not None:
        bpy.types.SpaceView3D.draw_handler_remove(_handle, "WINDOW")
        _handle = None
    forget_lines()
