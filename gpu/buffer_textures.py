"""Storage buffers also read as buffer textures (``samplerBuffer``, ``texelFetch``).

On llvmpipe a divergent SSBO read is a per-lane scalar loop (PERFORMANCE.md, session 3), while a
buffer-texture fetch goes through the texture unit's gather; the BVH nodes and triangles, read at
every node visit and triangle test, are read that way where the context can address them
(GL_MAX_TEXTURE_BUFFER_SIZE texels: 2²⁷ on llvmpipe, 2²⁷-2³⁰ on desktop GPUs; OpenGL 4.3 promises
only 2¹⁶). moderngl has no buffer textures, so ``glTexBuffer`` is called through the context's own
GL loader (EGL, WGL or OSMesa) over the moderngl buffers: a view, no copy, no memory of its own.
The shaders bind them by ``layout(binding = TEXTURE_UNIT_<NAME>)`` (gpu/contract.py).
``GREENFLUX_GEOMETRY_READS=storage`` turns them off (for the same-run comparisons of the bench).
"""

from __future__ import annotations

import ctypes
import os

from .contract import BINDING, TEXTURE_UNIT

GL_TEXTURE_BUFFER = 0x8C2A
GL_MAX_TEXTURE_BUFFER_SIZE = 0x8C2B
GL_RGBA32F = 0x8814
GL_RGBA32UI = 0x8D70
GL_TEXTURE0 = 0x84C0
TEXEL_BYTES = 16
READS_ENV = "GREENFLUX_GEOMETRY_READS"
# Internal format per viewed buffer: the nodes' child codes must keep their bits (NaN patterns).
FORMATS = {"BVH_NODES": GL_RGBA32UI, "TRIANGLES": GL_RGBA32F, "SENSOR_GEOMETRY": GL_RGBA32UI}


class _GL:
    """The few GL entry points moderngl does not wrap, from the context's loader."""

    def __init__(self, ctx):
        load = ctx.mglo._context.load_opengl_function
        u, i = ctypes.c_uint, ctypes.c_int

        def function(name, *argtypes):
            address = load(name)
            if not address:
                raise RuntimeError(f"{name} is missing on this OpenGL context")
            return ctypes.CFUNCTYPE(None, *argtypes)(address)

        self.gen_textures = function("glGenTextures", i, ctypes.POINTER(u))
        self.delete_textures = function("glDeleteTextures", i, ctypes.POINTER(u))
        self.bind_texture = function("glBindTexture", u, u)
        self.active_texture = function("glActiveTexture", u)
        self.tex_buffer = function("glTexBuffer", u, u, u)
        self.get_integerv = function("glGetIntegerv", u, ctypes.POINTER(i))


def max_texels(ctx) -> int:
    """GL_MAX_TEXTURE_BUFFER_SIZE of ``ctx`` (current): the most texels one buffer texture addresses."""
    value = ctypes.c_int(0)
    _GL(ctx).get_integerv(GL_MAX_TEXTURE_BUFFER_SIZE, ctypes.byref(value))
    return int(value.value)


class BufferTextures:
    """Buffer textures over moderngl buffers: ``{unit: (buffer, internal format)}``. :meth:`bind`
    before a dispatch, :meth:`release` before the buffers are released."""

    def __init__(self, ctx, views: dict):
        self._gl = gl = _GL(ctx)
        self._names: dict[int, int] = {}
        for unit, (buffer, internal_format) in views.items():
            name = ctypes.c_uint(0)
            gl.gen_textures(1, ctypes.byref(name))
            gl.bind_texture(GL_TEXTURE_BUFFER, name.value)
            gl.tex_buffer(GL_TEXTURE_BUFFER, internal_format, buffer.glo)
            self._names[unit] = name.value
        gl.bind_texture(GL_TEXTURE_BUFFER, 0)
        error = ctx.error
        if error != "GL_NO_ERROR":
            self.release()
            raise RuntimeError(f"glTexBuffer failed: {error}")

    def bind(self):
        for unit, name in self._names.items():
            self._gl.active_texture(GL_TEXTURE0 + unit)
            self._gl.bind_texture(GL_TEXTURE_BUFFER, name)

    def release(self):
        for name in self._names.values():
            self._gl.delete_textures(1, ctypes.byref(ctypes.c_uint(name)))
        self._names = {}


def geometry_reads() -> str:
    """How the trace reads its geometry: ``GREENFLUX_GEOMETRY_READS`` ('texture' by default, or
    'storage'); another value is refused by name."""
    choice = os.environ.get(READS_ENV, "").strip().lower() or "texture"
    if choice not in ("texture", "storage"):
        raise ValueError(f"{READS_ENV}={choice!r}: choose 'texture' or 'storage'")
    return choice


def geometry_textures(ctx, inputs: dict, reads: str = "texture") -> BufferTextures | None:
    """Buffer textures over the uploaded BVH nodes, triangles and sensor geometry, those of them
    the trace has (``inputs``: binding → moderngl buffer), or None where ``reads`` is 'storage'
    (:func:`geometry_reads`), the context lacks ``glTexBuffer``, or a buffer has more texels than
    the context addresses: then the shader reads the storage buffers."""
    if reads == "storage":
        return None
    buffers = {name: inputs[BINDING[name]] for name in TEXTURE_UNIT if BINDING[name] in inputs}
    try:
        limit = max_texels(ctx)
        if any(buffer.size // TEXEL_BYTES > limit for buffer in buffers.values()):
            return None
        return BufferTextures(ctx, {TEXTURE_UNIT[name]: (buffer, FORMATS[name]) for name, buffer in buffers.items()})
    except RuntimeError:  # no glTexBuffer on this context, or it failed: storage reads work everywhere
        return None
