"""Errors GreenFlux raises for bad input and missing capabilities.

Every message names the thing at fault (object, material, lamp, file or setting) so a user
can find it; nothing is traced when one is raised.
"""


class GreenFluxError(Exception):
    """Base class of every error GreenFlux raises on purpose."""


class InputError(GreenFluxError, ValueError):
    """A scene, material, lamp, spectrum or setting is invalid."""


class GLContextError(GreenFluxError, RuntimeError):
    """No usable headless OpenGL 4.3+ context (EGL or OSMesa) could be created."""
