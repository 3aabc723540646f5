"""The package is bpy-free and its command line runs."""

import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

import greenflux
from greenflux.apps.cli import main

ROOT = Path(greenflux.__file__).resolve().parent


def test_importing_greenflux_does_not_import_bpy():
    code = "import sys, greenflux, greenflux.gpu.tracer, greenflux.scenes.paper; print('bpy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_the_public_api_is_the_engine_s_own_objects():
    """``gf.X`` and ``from greenflux import X`` resolve lazily to the defining module's object."""
    from greenflux import Material, trace
    from greenflux.core.optics.material import Material as core_material
    from greenflux.gpu.tracer import trace as gpu_trace
    assert Material is core_material and trace is gpu_trace and greenflux.Scene is greenflux.core.geometry.scene.Scene
    assert set(greenflux.__all__) <= set(dir(greenflux))
    assert all(getattr(greenflux, name) is not None for name in greenflux.__all__)
    with pytest.raises(AttributeError, match="no attribute 'Nonesuch'"):
        greenflux.Nonesuch  # noqa: B018


def test_core_and_gpu_never_import_bpy():
    for folder in ("core", "gpu", "scenes", "benchmarks"):
        for path in (ROOT / folder).glob("*.py"):
            text = path.read_text()
            assert "import bpy" not in text and "from bpy" not in text, path


def test_manifest_names_the_extension():
    manifest = tomllib.loads((ROOT / "blender_manifest.toml").read_text())
    assert manifest["id"] == "greenflux" and manifest["type"] == "add-on"
    assert manifest["license"] == ["SPDX:GPL-3.0-or-later"]
    assert manifest["blender_version_min"] >= "4.2.0"


def test_demo_command_prints_a_closed_ledger(gl, capsys):
    assert main(["demo", "--paper", "--photons", "20000"]) == 0
    out = capsys.readouterr().out
    assert "ledger residual (relative): " in out and "photons/s" in out and "device: " in out
