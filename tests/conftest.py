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
