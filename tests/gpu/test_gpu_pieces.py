"""The GPU side's pieces: shader assembly with #line mapping, program cache, 64-bit tallies,
the OSMesa fallback giving the same photons as EGL, and the backends each platform tries."""

import ctypes.util
import os

import numpy as np
import pytest

import greenflux as gf
from greenflux.gpu.context import create_context
from greenflux.gpu.contract import define_lines as contract_lines
from greenflux.gpu.programs import ShaderCompileError, program_for
from greenflux.gpu.shader_source import SHADER_DIR, assemble
from greenflux.scenes.paper import complex_scene


def test_version_first_defines_injected_and_every_piece_compiles_alone(gl):
    src = assemble("trace.comp", {"N_CHANNELS": 7, "HAS_SUN": 0})
    lines = src.text.splitlines()
    assert lines[0] == "#version 430"
    assert "#define N_CHANNELS 7" in lines[1:4] and "#define HAS_SUN 0" in lines[1:4]
    assert src.files == ["trace.comp", "rng.glsl", "tally.glsl", "bvh.glsl", "lamps.glsl", "direction_table.glsl",
                         "surface.glsl", "instances.glsl", "sensors.glsl"]
    gl.compute_shader(src.text)  # the defaults in each piece make a complete program


def test_compile_errors_name_the_file_and_line(gl, tmp_path):
    (tmp_path / "main.comp").write_text('#version 430\nlayout(local_size_x = 1) in;\n#include "piece.glsl"\n'
                                        "void main() { f(); }\n")
    (tmp_path / "piece.glsl").write_text("// a piece\n\nvoid f() { undefined_thing = 1; }\n")
    src = assemble("main.comp", {}, shader_dir=tmp_path)
    with pytest.raises(Exception) as info:
        gl.compute_shader(src.text)
    assert "piece.glsl:3" in src.explain(str(info.value))


def test_programs_are_cached_per_defines(gl):
    a = program_for(gl, "trace.comp", {"N_CHANNELS": 3})
    assert program_for(gl, "trace.comp", {"N_CHANNELS": 3}) is a
    assert program_for(gl, "trace.comp", {"N_CHANNELS": 4}) is not a


def test_bad_define_is_reported_with_location(gl):
    with pytest.raises(ShaderCompileError, match=r"\.glsl:\d+|\.comp:\d+"):
        program_for(gl, "trace.comp", {"N_CHANNELS": "oops"})


def test_64_bit_tally_carries_exactly(gl):
    """Values near 2^32 added thousands of times carry into the high word without loss."""
    source = "\n".join([
        "#version 430", "#extension GL_ARB_gpu_shader_int64 : require", "#define N_CHANNELS 1", "#define N_LAMPS 1",
        *contract_lines(), (SHADER_DIR / "tally.glsl").read_text(),
        "layout(local_size_x = 64) in;",
        "layout(std430, binding = 11) readonly buffer Values { uint64_t values[]; };",
        "void main() { uint i = gl_GlobalInvocationID.x; TALLY_ADD(object_tally, i % 3u, values[i]); }",
    ])
    rng = np.random.default_rng(1)
    values = rng.integers(2**31, 2**33, size=64 * 200, dtype=np.uint64)
    program = gl.compute_shader(source)
    out = gl.buffer(reserve=3 * 8)
    out.clear()
    data = gl.buffer(values.tobytes())
    out.bind_to_storage_buffer(7)
    data.bind_to_storage_buffer(11)
    program.run(group_x=200)
    words = np.frombuffer(out.read(), dtype=np.uint32).reshape(3, 2)
    got = [int(lo) + (int(hi) << 32) for lo, hi in words]
    expected = [int(values[k::3].astype(object).sum()) for k in range(3)]
    assert got == expected
    out.release(), data.release()


def test_osmesa_fallback_traces_the_same_photons(gl):
    if ctypes.util.find_library("OSMesa") is None:
        if os.environ.get("CI"):  # .ci/run installs libosmesa6: its absence there is a failure
            pytest.fail("libOSMesa not installed in CI: the OSMesa fallback went untested")
        pytest.skip("libOSMesa not installed (Debian/Ubuntu: libosmesa6)")
    scene = complex_scene(cubes=20, seed=9, per_face=True)
    a = gf.trace(scene, photons=5_000, seed=3)
    b = gf.trace(scene, photons=5_000, seed=3, context=create_context("osmesa"))
    assert "llvmpipe" in b.device
    assert np.array_equal(a.absorbed("ground", per_face=True), b.absorbed("ground", per_face=True))


# --- which backend each platform tries ---------------------------------------------------------

class FakeBackends(dict):
    """Stands in for context.BACKENDS: records which backends were called and how; each fails,
    so create_context tries the platform's whole list and reports it."""

    def __init__(self, names):
        self.calls = []
        super().__init__({name: self._backend(name) for name in names})

    def _backend(self, name):
        def create(**options):
            self.calls.append((name, options))
            raise RuntimeError(f"no {name} here")
        return create


@pytest.mark.parametrize("platform, tried", [("linux", ["egl", "osmesa"]), ("win32", ["wgl"])])
def test_each_platform_tries_its_own_backends(monkeypatch, platform, tried):
    from greenflux.gpu import context
    fakes = FakeBackends(context.BACKENDS)
    monkeypatch.setattr(context, "BACKENDS", fakes)
    monkeypatch.setattr(context.sys, "platform", platform)
    monkeypatch.delenv("GREENFLUX_GL_BACKEND", raising=False)
    with pytest.raises(gf.GLContextError) as raised:
        create_context()
    assert [name for name, _ in fakes.calls] == tried
    assert "Tried " + "; ".join(f"{name}: no {name} here" for name in tried) in str(raised.value)


def test_windows_asks_moderngl_for_its_default_standalone_context(monkeypatch):
    """WGL is glcontext's default standalone backend on Windows (glcontext 3.1.0 accepts no
    backend named "wgl"), so _wgl gives moderngl no backend."""
    import moderngl

    from greenflux.gpu import context
    calls = []
    monkeypatch.setattr(moderngl, "create_context", lambda **kwargs: calls.append(kwargs) or "ctx")
    with pytest.raises(RuntimeError, match="Windows only"):  # elsewhere "no backend" means X11 or CGL
        context._wgl()
    monkeypatch.setattr(context.sys, "platform", "win32")
    assert context._wgl() == "ctx"
    assert calls == [{"require": 430, "standalone": True}]


def test_macos_gets_no_context_and_the_reason(monkeypatch):
    from greenflux.gpu import context
    fakes = FakeBackends(context.BACKENDS)
    monkeypatch.setattr(context, "BACKENDS", fakes)
    monkeypatch.setattr(context.sys, "platform", "darwin")
    monkeypatch.delenv("GREENFLUX_GL_BACKEND", raising=False)
    with pytest.raises(gf.GLContextError, match=r"macOS: its OpenGL stops at 4\.1, without the compute shaders"):
        create_context()
    assert fakes.calls == []
    # GREENFLUX_GL_BACKEND still forces one, on any platform
    monkeypatch.setenv("GREENFLUX_GL_BACKEND", "osmesa")
    with pytest.raises(gf.GLContextError, match="Tried osmesa: no osmesa here"):
        create_context()
    assert fakes.calls == [("osmesa", {})]
