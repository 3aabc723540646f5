"""Errors GreenFlux raises for bad input and missing capabilities.

Every message names the thing at fault (object, material, lamp, file or setting) so a user
can find it; nothing is traced when one is raised.
"""


class GreenFluxError(Exception):
    """Base class of every error GreenFlux raises on purpose."""


class InputError(GreenFluxError, ValueError):
    """A scene, material, lamp, spectrum or setting is invalid."""


class GLContextError(GreenFluxError, RuntimeError):
    """No usable headless OpenGL 4.3+ context (EGL, OSMesa or WGL) could be created."""


class UnsupportedBlenderError(GreenFluxError, RuntimeError):
    """This Blender, its Python or its platform cannot run the extension, or the extension's
    bundled modules are missing (compatibility.py); raised by register() before it registers
    anything."""
