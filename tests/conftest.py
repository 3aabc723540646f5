"""Shared fixtures: one real headless GL context (EGL on llvmpipe in CI) for every GPU test."""

import pytest

from greenflux.gpu.context import get_context


@pytest.fixture(scope="session")
def gl_context():
    """The process's GreenFlux context. Fails, rather than skips, when none can be made: CI has
    llvmpipe, so a missing context is a real breakage."""
    return get_context()


@pytest.fixture
def gl(gl_context):
    """The context, current for the test (a trace or another context may have changed that),
    with no GL error before or after."""
    with gl_context:
        assert gl_context.error == "GL_NO_ERROR"
        yield gl_context
        assert gl_context.error == "GL_NO_ERROR"


@pytest.fixture
def blender():
    """Real Blender (the PyPI bpy module, headless) with an empty scene and GreenFlux registered;
    unregistered afterwards, so every test also checks that unregister leaves nothing behind."""
    import bpy  # in requirements.txt: a missing bpy is a broken set-up, not a reason to skip

    import greenflux
    bpy.ops.wm.read_factory_settings(use_empty=True)
    greenflux.register()
    try:
        yield bpy
    finally:
        greenflux.unregister()
        bpy.ops.wm.read_factory_settings(use_empty=True)
