"""GreenFlux: full-spectral light simulation in greenhouses and plant canopies.

This folder is both the Python package ``greenflux`` (bpy-free engine: ``core/`` physics and data,
``gpu/`` the moderngl tracer) and the Blender extension (``operators/``, ``panels/``), whose
``register``/``unregister`` import Blender modules only when Blender calls them.

    import greenflux as gf
    scene = gf.Scene()
    scene.add_mesh("plant1", vertices, faces, gf.Material("leaf", reflectance=0.1, transmittance=0.05))
    scene.add_lamp(gf.SpotLamp(position=(0, 0, 10), direction=(0, 0, -1), half_angle=15.0, power=1000.0))
    res = gf.trace(scene, photons=10**6, seed=1, wavelengths=(300, 800, 5))
"""

from .core.errors import GLContextError, GreenFluxError, InputError
from .core.lamps import AreaLamp, PointLamp, SpotLamp, SunLamp
from .core.material import Material
from .core.result import TraceResult
from .core.scene import Mesh, Scene
from .core.spectrum import SpectralGrid, Spectrum
from .core.settings import TraceSettings
from .gpu.tracer import TraceJob, trace

__all__ = ["AreaLamp", "GLContextError", "GreenFluxError", "InputError", "Material", "Mesh", "PointLamp",
           "Scene", "SpectralGrid", "Spectrum", "SpotLamp", "SunLamp", "TraceJob", "TraceResult", "TraceSettings",
           "trace"]


def _blender_modules():
    from . import operators, panels, properties
    return (properties, operators, panels)


def register():
    """Blender entry point: properties, operators and panels (bpy is imported there only)."""
    for module in _blender_modules():
        module.register()


def unregister():
    for module in reversed(_blender_modules()):
        module.unregister()
