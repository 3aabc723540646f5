"""The one place GreenFlux creates an OpenGL context: standalone and headless, never Blender's.

Backends by platform: on Linux EGL (surfaceless, via glcontext), then OSMesa (Mesa's off-screen
library, loaded with ctypes); on Windows WGL (glcontext's standalone context there); on macOS none,
as its OpenGL stops at 4.1, without compute shaders. ``GREENFLUX_GL_BACKEND=egl|osmesa|wgl`` forces
one on any platform. Compute shaders need OpenGL 4.3 and 64-bit integers in shaders
(GL_ARB_gpu_shader_int64). When nothing works, GLContextError says what was tried and why each
failed. moderngl is imported when a context is first made, not with this module: the Blender
extension imports the tracer's modules when it is enabled, long before any trace.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys
from collections import deque
from typing import TYPE_CHECKING

from ..core.errors import GLContextError
from .mesa_runtime import load_mesa

if TYPE_CHECKING:
    import moderngl

REQUIRED_GL = 430
REQUIRED_EXTENSIONS = ("GL_ARB_gpu_shader_int64",)

_cache: dict[tuple, moderngl.Context] = {}


def _egl(libegl=None):
    import moderngl
    load_mesa()  # GREENFLUX_MESA_DIR: the project's own Mesa (gpu/mesa_runtime.py); else the system's
    settings = {"backend": "egl"}
    if libegl is not None:
        settings["libegl"] = libegl
    return moderngl.create_context(require=REQUIRED_GL, standalone=True, **settings)


def _wgl(libgl=None):
    # glcontext 3.1.0 knows no backend named "wgl" (get_backend_by_name accepts only "egl"): WGL is
    # its default standalone backend on Windows, chosen by giving moderngl no backend at all.
    if sys.platform != "win32":
        raise RuntimeError("WGL exists on Windows only")
    import moderngl
    settings = {} if libgl is None else {"libgl": libgl}
    return moderngl.create_context(require=REQUIRED_GL, standalone=True, **settings)


class _OSMesaLoader:
    """glcontext-style loader over an OSMesa context made current on a 1×1 buffer."""

    def __init__(self, library):
        lib = ctypes.CDLL(library)
        lib.OSMesaCreateContextAttribs.restype = ctypes.c_void_p
        lib.OSMesaCreateContextAttribs.argtypes = [ctypes.POINTER(ctypes.c_int), ctypes.c_void_p]
        lib.OSMesaMakeCurrent.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_uint, ctypes.c_int, ctypes.c_int]
        lib.OSMesaGetProcAddress.restype = ctypes.c_void_p
        lib.OSMesaGetProcAddress.argtypes = [ctypes.c_char_p]
        lib.OSMesaDestroyContext.argtypes = [ctypes.c_void_p]
        # OSMESA_FORMAT=RGBA, OSMESA_DEPTH_BITS=0, core profile 4.5 (osmesa.h constants).
        attribs = [0x22, 0x1908, 0x30, 0, 0x33, 0x34, 0x36, 4, 0x37, 5, 0]
        self._ctx = lib.OSMesaCreateContextAttribs((ctypes.c_int * len(attribs))(*attribs), None)
        if not self._ctx:
            raise RuntimeError("OSMesaCreateContextAttribs returned no context (core 4.5 unsupported?)")
        self._buffer = (ctypes.c_ubyte * 4)()
        if not lib.OSMesaMakeCurrent(self._ctx, self._buffer, 0x1401, 1, 1):  # GL_UNSIGNED_BYTE
            raise RuntimeError("OSMesaMakeCurrent failed")
        self._lib = lib

    def __enter__(self):  # moderngl calls this on `with ctx:`
        self._lib.OSMesaMakeCurrent(self._ctx, self._buffer, 0x1401, 1, 1)

    def __exit__(self, *exc):
        pass

    def load_opengl_function(self, name):
        return self._lib.OSMesaGetProcAddress(name.encode()) or 0

    def release(self):
        if self._ctx:
            self._lib.OSMesaDestroyContext(self._ctx)
            self._ctx = None


def _osmesa(library=None):
    library = library or ctypes.util.find_library("OSMesa")
    if not library:
        raise RuntimeError("libOSMesa not found (Debian/Ubuntu package libosmesa6)")
    import moderngl
    loader = _OSMesaLoader(library)
    # moderngl.init_context() minus its default-framebuffer probing, which OSMesa compute does not need.
    ctx = moderngl.Context.__new__(moderngl.Context)
    ctx.mglo, ctx.version_code = moderngl.mgl.create_context(context=loader)
    ctx._info, ctx._extensions, ctx.extra, ctx._gc_mode = None, None, None, None
    ctx._objects, ctx._screen, ctx.fbo = deque(), None, None
    ctx._greenflux_loader = loader  # keep the OSMesa context alive with the moderngl one
    return ctx


BACKENDS = {"egl": _egl, "osmesa": _osmesa, "wgl": _wgl}
# What to install when every backend tried failed, by the first one tried.
_REMEDIES = {
    "egl": "Install Mesa's EGL (libegl1 + libgl1-mesa-dri) or OSMesa (libosmesa6), or a GPU driver with EGL.",
    "osmesa": "Install Mesa's OSMesa (libosmesa6).",
    "wgl": "Install the GPU maker's current driver (the one Windows installs may lack OpenGL 4.3).",
}


def platform_backends(platform: str | None = None) -> tuple[str, ...]:
    """The backends tried, in order, on ``platform`` (``sys.platform`` by default)."""
    platform = platform or sys.platform
    if platform == "win32":
        return ("wgl",)
    if platform == "darwin":
        raise GLContextError(
            "no OpenGL context on macOS: its OpenGL stops at 4.1, without the compute shaders "
            "(OpenGL 4.3) GreenFlux traces with. GREENFLUX_GL_BACKEND=osmesa forces Mesa's OSMesa, "
            "if one is installed.")
    return ("egl", "osmesa")


def _check(ctx, backend):
    if ctx.version_code < REQUIRED_GL:
        raise RuntimeError(f"OpenGL {ctx.version_code / 100:.1f} < 4.3 (compute shaders)")
    missing = [e for e in REQUIRED_EXTENSIONS if e not in ctx.extensions]
    if missing:
        raise RuntimeError(f"missing {', '.join(missing)} on {ctx.info.get('GL_RENDERER', '?')}")
    return ctx


def create_context(backend: str | None = None, **options) -> moderngl.Context:
    """A new standalone context; ``backend`` None tries the platform's (:func:`platform_backends`).
    ``options`` go to the backend (``libegl=`` path for EGL, ``library=`` path for OSMesa,
    ``libgl=`` for WGL)."""
    backend = backend or os.environ.get("GREENFLUX_GL_BACKEND") or None
    names = [backend] if backend else platform_backends()
    failures = []
    for name in names:
        if name not in BACKENDS:
            raise GLContextError(f"unknown GL backend {name!r}: choose one of {', '.join(BACKENDS)}")
        try:
            ctx = BACKENDS[name](**options) if backend else BACKENDS[name]()
            return _check(ctx, name)
        except Exception as exc:  # each backend fails in its own way; all are reported together
            failures.append(f"{name}: {exc}")
    raise GLContextError(
        "no usable headless OpenGL 4.3 context with 64-bit shader integers. Tried "
        + "; ".join(failures)
        + ". " + _REMEDIES[names[0]])


def get_context(backend: str | None = None) -> moderngl.Context:
    """The shared context for this process (created on first use), per backend choice."""
    key = (backend or os.environ.get("GREENFLUX_GL_BACKEND") or "auto",)
    if key not in _cache:
        _cache[key] = create_context(backend)
    return _cache[key]


def describe(ctx: moderngl.Context) -> str:
    """One line naming the device, e.g. for benchmark output."""
    info = ctx.info
    return f"{info.get('GL_RENDERER', '?')} | {info.get('GL_VERSION', '?')} | {info.get('GL_VENDOR', '?')}"


# Free device memory, where the driver tells it (KiB): NVIDIA's GL_NVX_gpu_memory_info
# (GPU_MEMORY_INFO_CURRENT_AVAILABLE_VIDMEM_NVX) and AMD's GL_ATI_meminfo (VBO_FREE_MEMORY_ATI,
# whose first of four values is the total free). Core OpenGL has no such query.
_FREE_MEMORY_QUERIES = (("GL_NVX_gpu_memory_info", 0x9049), ("GL_ATI_meminfo", 0x87FB))


def free_device_memory_bytes(ctx: moderngl.Context) -> int | None:
    """Bytes of device memory free now, as the driver reports it; None where it reports none
    (Intel, llvmpipe, whose buffers are host memory) or the query cannot be made. ``ctx`` must
    be current."""
    for extension, name in _FREE_MEMORY_QUERIES:
        if extension not in ctx.extensions:
            continue
        try:  # glGetIntegerv through the context's own loader (EGL, WGL or OSMesa)
            address = ctx.mglo._context.load_opengl_function("glGetIntegerv")
        except (AttributeError, TypeError):
            return None
        if not address:
            return None
        get = ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.POINTER(ctypes.c_int))(address)
        values = (ctypes.c_int * 4)()
        get(name, values)
        if ctx.error != "GL_NO_ERROR" or values[0] <= 0:
            return None
        return int(values[0]) * 1024
    return None
