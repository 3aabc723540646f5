"""The Blender side's bridge between bpy data and the bpy-free core.

``export`` turns an evaluated depsgraph into a core :class:`~greenflux.core.geometry.scene.Scene`
(with ``materials``, ``lights``/``luminaires``, ``sensors`` and ``daylight`` for the mappings it
needs, the daylight's light components among them); ``light_model`` maps the panel's properties to
one TraceSettings value and back (the trace itself, split into components or not, is
gpu/tracer.py's job); ``results`` (with ``sensors`` and ``charts``) writes a core result back onto
the meshes; ``previews`` draws a light's distribution (core.light.distribution_views) and a
leaf's optics (``optics``) when their settings change; ``trace_outlook`` says what the last trace
tells of the next. Only the modules that take bpy data import bpy (lazily where they can);
``daylight``, ``optics``, ``light_model``, ``trace_outlook`` and ``luminaires`` are bpy-free.
"""

from ..core.errors import InputError

# Faces measured per face at most under Measure "Automatic" (all such objects of a trace together):
# at 100 buckets about 0.6 GiB of host memory for the per-batch tallies (gpu/estimate.py).
AUTO_FACE_BUDGET = 100_000


class ExportError(InputError):
    """The Blender scene cannot be exported as it is; the message names the object, material,
    light or file at fault. Nothing in the .blend has been changed when it is raised."""


def typed(value) -> float:
    """A Blender FloatProperty's value as the decimal the user typed. Blender stores float32, so
    0.6 reads back as 0.60000002 and 0.6 + 0.4 exceeds 1 by 3e-8, beyond the core's 1e-9 slack on
    R + T <= 1; seven significant digits recover what was typed."""
    return float(f"{float(value):.7g}")
