"""Compile specialised compute programs once per (context, shader, defines) and keep them."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .shader_source import assemble

if TYPE_CHECKING:  # imported with the first context (gpu.context), not with this module
    import moderngl


class ShaderCompileError(RuntimeError):
    """GLSL did not compile; the message points at shaders/<file>:<line>."""


def program_for(ctx: moderngl.Context, entry: str, defines: dict) -> moderngl.ComputeShader:
    # The cache lives on the context: programs die with it, and a new context never sees stale ones.
    _programs = ctx.__dict__.setdefault("_greenflux_programs", {})
    key = (entry, tuple(sorted((k, int(v) if isinstance(v, bool) else v) for k, v in defines.items())))
    if key not in _programs:
        import moderngl
        source = assemble(entry, defines)
        try:
            _programs[key] = ctx.compute_shader(source.text)
        except moderngl.Error as exc:
            raise ShaderCompileError(f"{entry} with {dict(key[1])}:\n{source.explain(str(exc))}") from None
    return _programs[key]
