"""The pure tests: bpy-free, GPU-free physics and data (``pytest tests/core`` runs them alone).

Every test here runs with Blender's module and GL contexts out of reach, so a test that needs
either fails here and belongs in ``tests/blender`` or ``tests/gpu``."""

import sys

import pytest

import moderngl


@pytest.fixture(autouse=True)
def no_blender_and_no_gl(monkeypatch):
    monkeypatch.setitem(sys.modules, "bpy", None)  # `import bpy` raises ImportError

    def refuse(*args, **kwargs):
        raise AssertionError("a test in tests/core made a GL context: it belongs in tests/gpu")

    monkeypatch.setattr(moderngl, "create_context", refuse)
