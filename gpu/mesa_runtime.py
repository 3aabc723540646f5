"""A Mesa of the project's own as the CPU device: loaded in-process, before the first EGL context.

Mesa 25's llvmpipe traces 1.5-2× faster than Debian 12's Mesa 22.3 and has no per-invocation loop
limit (PERFORMANCE.md; tests/gpu/test_extremes.py). ``make venv`` fetches it from Debian's
bookworm-backports into ``.mesa/`` where the system's Mesa is older (tools/mesa_backports.py),
and the Makefile and ``python -m greenflux`` point ``GREENFLUX_MESA_DIR`` at it. Then, before the
first EGL context, :func:`load_mesa` makes libglvnd's EGL choose that Mesa
(``__EGL_VENDOR_LIBRARY_FILENAMES``, the vendor file naming its ``libEGL_mesa.so.0`` by absolute
path) and loads the libraries that one needs, by absolute path and in dependency order, so that
no ``LD_LIBRARY_PATH`` is needed. Without ``GREENFLUX_MESA_DIR`` nothing changes: the engine uses
whatever Mesa or GPU driver the machine has.

Which Mesa ran is in ``res.device`` (its GL_VERSION, e.g. "4.5 (Core Profile) Mesa 25.0.7").
"""

from __future__ import annotations

import ctypes
import os
import re
from pathlib import Path

from ..core.errors import GLContextError

MESA_DIR_ENV = "GREENFLUX_MESA_DIR"
VENDOR_FILE = "50_mesa.json"
LIB_DIR = Path("usr/lib/x86_64-linux-gnu")
# Loaded before libEGL_mesa, each after what it links to (Debian's mesa-libgallium 25.0 and libgbm1).
PRELOAD = ("libdrm.so.2", "libdrm_amdgpu.so.1", "libdrm_intel.so.1", "libgallium-*.so", "libgbm.so.1")
FIRST_WITHOUT_LOOP_LIMIT = (25, 0)
_loaded: list[Path] = []


def mesa_folder() -> Path | None:
    """The folder ``GREENFLUX_MESA_DIR`` names, or None when it is unset or empty."""
    folder = os.environ.get(MESA_DIR_ENV, "").strip()
    return Path(folder) if folder else None


def load_mesa(folder=None) -> Path | None:
    """Make the next EGL context use the Mesa unpacked in ``folder`` (default: ``GREENFLUX_MESA_DIR``).
    Returns its vendor file, or None when no folder is set. GLContextError names the folder and what
    is missing. Call before the first EGL context: EGL chooses its vendor once per process."""
    folder = Path(folder) if folder is not None else mesa_folder()
    if folder is None:
        return None
    vendor, libs = folder / VENDOR_FILE, folder / LIB_DIR
    if not vendor.is_file() or not libs.is_dir():
        raise GLContextError(f"{MESA_DIR_ENV}={str(folder)!r}: expected {VENDOR_FILE} and {LIB_DIR}/ there "
                             f"(made by tools/mesa_backports.py); unset it to use the system's Mesa")
    paths = []
    for pattern in PRELOAD:
        found = sorted(libs.glob(pattern))
        if not found:
            raise GLContextError(f"{MESA_DIR_ENV}={str(folder)!r}: no {pattern} in {LIB_DIR}/")
        paths.append(found[-1])
    if _loaded:  # once per process: EGL has chosen its vendor already
        return vendor
    try:
        for path in paths:
            ctypes.CDLL(str(path), mode=ctypes.RTLD_GLOBAL)
    except OSError as exc:
        raise GLContextError(f"{MESA_DIR_ENV}={str(folder)!r}: cannot load {path.name} ({exc})") from None
    os.environ["__EGL_VENDOR_LIBRARY_FILENAMES"] = str(vendor)
    _loaded.extend(paths)
    return vendor


def loaded_mesa() -> Path | None:
    """The folder whose Mesa this process loaded (:func:`load_mesa`), or None (the system's GL)."""
    return _loaded[0].parents[len(LIB_DIR.parts)] if _loaded else None


def mesa_version(device: str) -> tuple[int, int] | None:
    """(major, minor) of the Mesa named in a device line or GL_VERSION ("... Mesa 25.0.7 ..."), or
    None for another driver."""
    match = re.search(r"\bMesa (\d+)\.(\d+)", device)
    return (int(match.group(1)), int(match.group(2))) if match else None


def has_loop_limit(device: str) -> bool:
    """Whether this device ends a shader invocation's loops after 65 535 iterations in all:
    llvmpipe before Mesa 25 (tests/gpu/test_extremes.py shows both sides)."""
    version = mesa_version(device)
    return "llvmpipe" in device and (version is None or version < FIRST_WITHOUT_LOOP_LIMIT)
