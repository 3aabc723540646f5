"""Shared fixtures: one real headless GL context (EGL on llvmpipe in CI) for every GPU test."""

import pytest

from greenflux.gpu.context import get_context


@pytest.fixture(scope="session")
def gl():
    """The process's GreenFlux context. Fails, rather than skips, when none can be made: CI has
    llvmpipe, so a missing context is a real breakage."""
    ctx = get_context()
    assert ctx.error == "GL_NO_ERROR"
    yield ctx
    assert ctx.error == "GL_NO_ERROR"


@pytest.fixture(autouse=True)
def _no_gl_errors(request):
    """Every test that used the context leaves no GL error behind."""
    yield
    if "gl" in request.fixturenames:
        ctx = request.getfixturevalue("gl")
        assert ctx.error == "GL_NO_ERROR"
