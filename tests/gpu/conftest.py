"""Tests that trace or dispatch on a GL context (EGL on llvmpipe in CI): the engine against
analytic truth, the ledger and independent implementations. They need no Blender."""
