"""A set of output files replaced as one step: never a new file beside an old run's files.

The files are written into a hidden staging folder inside the target folder (the same file
system, so moving them is a rename), then committed: under held interrupts and a lock on the
folder, a marker file ``INCOMPLETE.txt`` is written, the previous set's files (listed in the
manifest ``.greenflux-files.json``) are removed, the new ones renamed into place, the manifest
written, and the marker removed last. So a reader finds either the previous complete set, the new
complete set, or, if the process died inside the commit (power loss, SIGKILL), ``INCOMPLETE.txt``
saying so. A failure while staging (full disk, an error in a chart) removes the staging folder and
leaves the previous set as it was. A set that is itself incomplete (the partial results of an
interrupted trace) is committed with its marker kept, stating why.

Files in the folder that no set wrote (a user's own notes) are left alone. Concurrent runs to one
folder take turns at the commit (``fcntl.flock`` where it exists); the last to commit wins.
"""

from __future__ import annotations

import json
import os
import shutil
import uuid
from contextlib import contextmanager
from pathlib import Path

from ..interrupts import held_interrupts

MARKER = "INCOMPLETE.txt"
MANIFEST = ".greenflux-files.json"
LOCK = ".greenflux-lock"
STAGING_PREFIX = ".greenflux-staging-"


@contextmanager
def _folder_lock(folder: Path):
    with open(folder / LOCK, "a+b") as lock:
        try:
            import fcntl
        except ImportError:  # Windows: no advisory lock; commits of concurrent runs may interleave
            yield
            return
        fcntl.flock(lock.fileno(), fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock.fileno(), fcntl.LOCK_UN)


def _fsync(path: Path):
    """Flush ``path`` (a file, or a folder's entries where the system allows) to the disk."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def previous_files(folder) -> list[str]:
    """The names the last committed set in ``folder`` wrote ([] if none)."""
    try:
        names = json.loads((Path(folder) / MANIFEST).read_text(encoding="utf-8"))["files"]
    except (OSError, ValueError, KeyError, TypeError):
        return []
    return [n for n in names if isinstance(n, str) and n == Path(n).name and not n.startswith(".")]


def is_incomplete(folder) -> bool:
    return (Path(folder) / MARKER).exists()


@contextmanager
def file_set(folder, incomplete: str | None = None):
    """Stage a set of files for ``folder`` (created if needed): yields the staging folder to write
    them into (plain names, no subfolders); on leaving without an exception, commits them (module
    docstring). ``incomplete``: the set is partial, and this text stays in ``INCOMPLETE.txt``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    _remove_abandoned_staging(folder)
    staging = folder / f"{STAGING_PREFIX}{os.getpid()}-{uuid.uuid4().hex[:8]}"
    staging.mkdir()
    try:
        yield staging
        for path in staging.iterdir():
            _fsync(path)
        _commit(folder, staging, incomplete)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def _remove_abandoned_staging(folder: Path):
    """Staging folders of runs that died before committing (POSIX, where a process id can be
    probed without side effects)."""
    if os.name != "posix":
        return
    for path in folder.glob(STAGING_PREFIX + "*"):
        try:
            pid = int(path.name[len(STAGING_PREFIX):].split("-")[0])
            os.kill(pid, 0)
        except ValueError:
            continue
        except ProcessLookupError:
            shutil.rmtree(path, ignore_errors=True)
        except PermissionError:  # alive, someone else's
            continue


def _commit(folder: Path, staging: Path, incomplete: str | None):
    names = sorted(p.name for p in staging.iterdir())
    marker = folder / MARKER
    with held_interrupts(), _folder_lock(folder):
        marker.write_text("A GreenFlux run was replacing the files in this folder and did not finish: "
                          "they may be a mix of two runs.\n", encoding="utf-8")
        _fsync(marker)
        for stale in set(previous_files(folder)) - set(names):
            (folder / stale).unlink(missing_ok=True)
        for name in names:
            os.replace(staging / name, folder / name)
        manifest = folder / (MANIFEST + ".new")
        manifest.write_text(json.dumps({"files": names}) + "\n", encoding="utf-8")
        os.replace(manifest, folder / MANIFEST)
        _fsync(folder)
        if incomplete:
            marker.write_text(incomplete.rstrip("\n") + "\n", encoding="utf-8")
        else:
            marker.unlink()
        _fsync(folder)
