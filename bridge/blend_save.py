"""Save the open .blend so that the file on disk is never left cut short.

``bpy.ops.wm.save_mainfile()`` reports FINISHED even when the disk fills during the write and
leaves a truncated file in place that Blender cannot reopen ("Missing DNA block"). Instead a copy
is saved next to the file (``save_as_mainfile(copy=True)``), verified, and renamed over the file
in one step; the previous version becomes ``FILE.blend1`` as with Blender's own save (one backup
version). A copy that fails verification is removed, and the file stays byte for byte as it was.

The check (:func:`check_blend_file`) reads the file's header and its last block: a .blend, zstd
compressed (Blender 3.0+) or not, ends with an ``ENDB`` block head of the header's format
(Blender's ``BLO_readfile``/``writefile.cc``: 12-byte header ``BLENDER-v``/``BLENDER_v`` with 24-
or 20-byte block heads; the 17-byte ``BLENDER17-01v`` header of 5.0+ with 32-byte ones), and then
Blender itself lists the file's data blocks (``bpy.data.libraries.load``).
"""

from __future__ import annotations

import io
import os
from pathlib import Path

from ..core.interrupts import held_interrupts

ZSTD_MAGIC = b"\x28\xb5\x2f\xfd"
_ENDB = b"ENDB"


class BlendSaveError(OSError):
    """The .blend could not be saved whole; the file on disk is unchanged."""


def _uncompressed(data: bytes) -> bytes | None:
    """The .blend's bytes, decompressed; None for a compressed file where zstandard is missing."""
    if not data.startswith(ZSTD_MAGIC):
        return data
    try:
        import zstandard  # in Blender's own Python (and required by the PyPI bpy)
    except ImportError:
        return None
    try:
        return zstandard.ZstdDecompressor().stream_reader(io.BytesIO(data), read_across_frames=True).read()
    except zstandard.ZstdError as exc:
        raise ValueError(f"its zstd stream is broken ({exc})") from None


def _block_head_size(header: bytes) -> int:
    """The size of a block head for the file header ``header`` (the file's first 17 bytes)."""
    if header.startswith(b"BLENDER17-01"):
        return 32
    if header[7:8] in (b"-", b"_") and header[8:9] in (b"v", b"V"):
        return 24 if header[7:8] == b"-" else 20
    raise ValueError(f"its header {header[:12]!r} is not a .blend header")


def check_blend_file(path) -> None:
    """Raise ValueError saying what is wrong unless ``path`` is a whole .blend (module docstring)."""
    data = _uncompressed(Path(path).read_bytes())
    if data is not None:
        _check_blocks(data)
    import bpy
    try:
        with bpy.data.libraries.load(str(path)) as (_source, _target):
            pass
    except OSError as exc:
        raise ValueError(f"Blender cannot read it ({str(exc).strip()})") from None


def _check_blocks(data: bytes):
    if not data.startswith(b"BLENDER"):
        raise ValueError("it does not start with a .blend header")
    size = _block_head_size(data[:17])
    tail = data[-size:]
    if len(data) < 17 + size or not tail.startswith(_ENDB):
        raise ValueError("it does not end with the ENDB block (cut short)")


def save_blend_verified(path=None) -> Path:
    """Save the open file to ``path`` (default: its own path) through a verified copy (module
    docstring). Raises BlendSaveError with the file unchanged if anything fails."""
    import bpy
    path = Path(path or bpy.data.filepath)
    copy = path.with_name(f".{path.name}.greenflux-{os.getpid()}.blend")
    try:
        with held_interrupts():
            try:
                result = bpy.ops.wm.save_as_mainfile(filepath=str(copy), copy=True, check_existing=False)
            except RuntimeError as exc:
                raise BlendSaveError(f"the .blend was not saved ({str(exc).strip() or 'Blender refused'}); "
                                     f"the file is unchanged") from None
            if "FINISHED" not in result or not copy.is_file():
                raise BlendSaveError("the .blend was not saved (Blender did not write it); the file is unchanged")
            try:
                check_blend_file(copy)
            except (ValueError, OSError) as exc:
                raise BlendSaveError(f"the .blend was not saved: the written copy is not a whole .blend ({exc}; "
                                     f"is the disk full?); the file is unchanged") from None
            _keep_backup(path)
            os.replace(copy, path)
    finally:
        for leftover in (copy, copy.with_name(copy.name + "1"), copy.with_name(copy.name + "@")):
            leftover.unlink(missing_ok=True)
    return path


def _keep_backup(path: Path):
    """``FILE.blend1`` = the version about to be replaced (a hard link: no space, no copy)."""
    if not path.exists():
        return
    backup, fresh = path.with_name(path.name + "1"), path.with_name(f".{path.name}1.greenflux-{os.getpid()}")
    fresh.unlink(missing_ok=True)
    try:
        os.link(path, fresh)
    except OSError:  # a file system without hard links: no backup rather than a copy on a full disk
        return
    os.replace(fresh, backup)
