"""The GPU contract (gpu/contract.py) is the only place its numbers live: the shaders use its
names, every entry is used on both sides, every lamp class names a kind of it, and an assembled
shader carries it (a piece compiled without it stops at its #error)."""

import re
from pathlib import Path

import pytest

import greenflux as gf
from greenflux.core.daylight.sky_lamp import SkyLamp
from greenflux.core.light.lamps import Lamp
from greenflux.core.light.linear_lamp import LinearLamp
from greenflux.core.light.photometric_lamp import PhotometricLamp
from greenflux.gpu import contract
from greenflux.gpu.shader_source import SHADER_DIR, assemble

GPU_DIR = Path(contract.__file__).resolve().parent
SHADERS = {p.name: p.read_text() for p in sorted(SHADER_DIR.iterdir()) if p.suffix in (".glsl", ".comp")}
PYTHON = "\n".join(p.read_text() for p in sorted(GPU_DIR.glob("*.py")) if p.name != "contract.py")


def _code(text):
    """GLSL without its comments (a comment may quote numbers)."""
    return re.sub(r"/\*.*?\*/", "", re.sub(r"//[^\n]*", "", text), flags=re.S)


def _hits(pattern):
    return [f"{name}: {m.group(0)}" for name, text in SHADERS.items() for m in re.finditer(pattern, _code(text))]


def test_no_literal_where_a_contract_name_belongs():
    assert not _hits(r"binding\s*=\s*\d"), "binding points are BINDING_<NAME> (gpu/contract.py)"
    assert not _hits(r"kind\s*[!=]=\s*\d"), "lamp kinds are LAMP_<KIND> (gpu/contract.py LAMP_KINDS)"
    names = "|".join(map(re.escape, contract.contract_defines()))
    assert not _hits(rf"#\s*define\s+({names})\b"), "contract names are defined by the assembler only"
    flags = "|".join(k.flag for k in contract.LAMP_KINDS.values())
    assert not _hits(rf"#\s*define\s+({flags})\b"), "lamp-kind flags default in gpu/contract.py"
    # The strides and categories in literal form: [6 * l], [8 * inst], 8 categories.
    assert not _hits(r"\[\s*(?:[3468]u?)\s*\*"), "record strides are <RECORD>_VEC4S (gpu/contract.py)"


def test_every_contract_entry_is_used_by_the_shaders_and_by_python():
    code = "\n".join(_code(t) for t in SHADERS.values())
    for name in contract.BINDING:
        assert re.search(rf"binding\s*=\s*BINDING_{name}\)", code), f"no buffer at BINDING_{name}"
        assert f"BINDING.{name}" in PYTHON, f"gpu/*.py never binds BINDING.{name}"
    for name in contract.RECORD_VEC4S:
        assert re.search(rf"\b{name}_VEC4S\b", code), f"{name}_VEC4S unused in the shaders"
        assert f"RECORD_VEC4S.{name}" in PYTHON, f"gpu/*.py never packs RECORD_VEC4S.{name}"
    for name in contract.LEDGER:
        assert re.search(rf"\bLEDGER_{name}\b", code), f"LEDGER_{name} never tallied"
        assert f"LEDGER.{name}" in PYTHON, f"gpu/*.py never reads LEDGER.{name}"
    lamps = _code(SHADERS["lamps.glsl"])
    for kind in contract.LAMP_KINDS.values():
        assert re.search(rf"kind == {kind.shader_name}\b", lamps), f"no emission branch for {kind.shader_name}"
        assert re.search(rf"#if[^\n]*\b{kind.flag}\b", lamps), f"{kind.shader_name}'s code is not under {kind.flag}"


def _lamp_classes(cls=Lamp):
    for sub in cls.__subclasses__():
        yield sub
        yield from _lamp_classes(sub)


def test_every_lamp_class_declares_a_contract_kind():
    classes = {cls.__name__: cls for cls in _lamp_classes()}
    assert {"PointLamp", "SpotLamp", "SunLamp", "AreaLamp", "PhotometricLamp", "SkyLamp", "LinearLamp"} <= set(classes)
    declared = {cls.kind for cls in classes.values()}
    disc = gf.AreaLamp((0, 0, 1), power=1.0, radius=0.1)  # an AreaLamp is a rect or a disc by its shape
    declared.add(disc.kind)
    assert declared == set(contract.LAMP_KINDS), declared ^ set(contract.LAMP_KINDS)
    assert (SkyLamp.kind, PhotometricLamp.kind, LinearLamp.kind) == ("sky", "photometric", "linear")
    with pytest.raises(ValueError, match="not in gpu/contract.py"):
        contract.lamp_kind("laser")


def test_features_name_only_the_kinds_present():
    features = contract.lamp_features({"linear", "spot"})
    assert features["HAS_LINEAR"] and features["HAS_SPOT"] and not features["HAS_POINT"]
    assert set(features) == {k.flag for k in contract.LAMP_KINDS.values()}


def test_assembled_shader_carries_the_contract(gl):
    text = assemble("trace.comp", {"HAS_SPOT": 0}).text
    for name, value in contract.contract_defines().items():
        assert f"\n#define {name} {value}\n" in text
    assert "\n#define HAS_SPOT 0\n" in text and "\n#define HAS_SPOT 1\n" not in text
    assert "\n#define HAS_LINEAR 1\n" in text  # a kind the features leave out is compiled in
    gl.compute_shader(text)
    with pytest.raises(ValueError, match="redefine GPU contract names"):
        assemble("trace.comp", {"BINDING_LAMPS": 3})
    # A piece compiled without the assembler stops at the contract's #error, not at a stray name.
    raw = "\n".join(["#version 430", "#extension GL_ARB_gpu_shader_int64 : require", SHADERS["tally.glsl"],
                     "layout(local_size_x = 1) in;", "void main() {}"])
    with pytest.raises(Exception, match="GPU contract"):
        gl.compute_shader(raw)
