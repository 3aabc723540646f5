"""Where the Blender extension runs, declared once: Blender and Python versions, platforms, the
numpy each Blender ships, and the modules the bundled wheels must provide.

``tools/build_extension.py`` resolves the wheels from these, ``register()`` checks them before it
touches Blender (so an unsupported Blender gets one message and no half-registered add-on), and
the tests compare the built zips with them. Imports nothing beyond the standard library.
"""

from __future__ import annotations

import importlib.util
import sys

# Python of the supported Blender series -> (first series, last series), both tested.
# Blender 4.2-5.0 run Python 3.11 with numpy 1.26; Blender 5.1-5.2 run Python 3.13 with numpy 2.x.
BLENDER_PYTHONS = {"3.11": ((4, 2), (5, 0)), "3.13": ((5, 1), (5, 2))}
# The numpy Blender ships with each Python (the PyPI bpy module's own requirement): the resolver
# must choose wheels that work with it, and none is bundled.
BLENDER_NUMPY = {"3.11": "numpy>=1.26,<2", "3.13": "numpy>=2.2,<3"}
# Blender platform -> pip platform tags of the wheels to bundle. macOS is left out on purpose:
# its OpenGL stops at 4.1, without the compute shaders the tracer needs (README, "In Blender").
PLATFORMS = {"linux-x64": ("manylinux_2_28_x86_64", "manylinux2014_x86_64"), "windows-x64": ("win_amd64",)}
# Import names the add-on needs at run time beyond Blender's own modules (numpy included).
RUNTIME_MODULES = ("moderngl", "glcontext", "colour", "scipy", "matplotlib")


def _version_text(version) -> str:
    return ".".join(str(v) for v in version)


def blender_platform(platform: str | None = None, machine: str | None = None) -> str:
    """This machine as a manifest platform name (``linux-x64``, ``windows-x64``, ``macos-arm64``...)."""
    import platform as _platform
    platform = platform or sys.platform
    machine = (machine or _platform.machine()).lower()
    arch = {"x86_64": "x64", "amd64": "x64", "arm64": "arm64", "aarch64": "arm64"}.get(machine, machine)
    system = "windows" if platform.startswith("win") else "macos" if platform == "darwin" else \
        "linux" if platform.startswith("linux") else platform
    return f"{system}-{arch}"


def manifest_version_range() -> tuple[str, str]:
    """The manifest's ``blender_version_min`` and ``blender_version_max`` (the first Blender not
    supported, as the manifest's maximum is exclusive)."""
    first = min(lo for lo, _ in BLENDER_PYTHONS.values())
    last = max(hi for _, hi in BLENDER_PYTHONS.values())
    return f"{first[0]}.{first[1]}.0", f"{last[0]}.{last[1] + 1}.0"


def supported_text() -> str:
    """One line naming what the extension supports."""
    series = ", ".join(f"Blender {lo[0]}.{lo[1]}-{hi[0]}.{hi[1]} (Python {python})"
                       for python, (lo, hi) in BLENDER_PYTHONS.items())
    return f"GreenFlux supports {series} on {' and '.join(PLATFORMS)}"


def unsupported_reason(blender_version, python_version=None, platform=None, find_spec=None) -> str | None:
    """Why this Blender cannot run the extension, as one message naming the Blender and Python
    versions and what is supported; None when it can. ``find_spec`` (default importlib's) looks
    for the bundled modules without importing them."""
    python = _version_text((python_version or sys.version_info)[:2])
    platform = platform or blender_platform()
    find_spec = find_spec or importlib.util.find_spec
    here = f"Blender {_version_text(blender_version)} (Python {python}, {platform})"
    if platform not in PLATFORMS:
        why = ("macOS's OpenGL stops at 4.1, without the compute shaders GreenFlux traces with"
               if platform.startswith("macos") else f"no wheels are built for {platform}")
        return f"{here} is not supported: {why}. {supported_text()}."
    if python not in BLENDER_PYTHONS:
        return f"{here} is not supported: its Python has no bundled wheels. {supported_text()}."
    missing = [m for m in RUNTIME_MODULES if find_spec(m) is None]
    if missing:
        return (f"{here}: the extension's wheels for {', '.join(missing)} are not installed (a zip built for "
                f"another platform, or an incomplete install). {supported_text()}; reinstall the zip for "
                f"{platform}.")
    return None
