"""``python -m greenflux run`` when things go wrong (issue 12): a full disk while the .blend or the
reports are written, and Ctrl-C at every stage (start-up, tracing, writing reports, saving the
.blend), sent as real signals to a real CLI process. Whatever happens, the .blend is byte-identical
or replaced by a verified whole one, and the output folder holds a complete set of reports or says
it is incomplete.

The full-disk cases need a small tmpfs (``mount``, root). They skip with a message where mounting
is not allowed, except under CI (``CI`` set), which runs as root and must run them."""

import hashlib
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from greenflux.core.results.file_set import MARKER, STAGING_PREFIX
from test_cli_run import PLANE, RUN_TIMEOUT_S, _black_plane_blend, _run_cli

HOOKED = """
import os, signal, sys
import greenflux.apps.batch as batch
from greenflux.apps.cli import main
stage, after = sys.argv[1], int(sys.argv[2])
def interrupt(reached, batches):
    if reached == stage and batches >= after:
        batch.on_stage = None
        os.kill(os.getpid(), signal.SIGINT)
batch.on_stage = interrupt
sys.exit(main(sys.argv[3:]))
"""


def _digest(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _run_interrupted_at(stage, after, *args):
    return subprocess.run([sys.executable, "-c", HOOKED, stage, str(after), "run", *map(str, args)],
                          capture_output=True, text=True, timeout=RUN_TIMEOUT_S)


def _messages(stderr):
    return [line for line in stderr.splitlines() if line.startswith("greenflux")]


def _reports_whole(out):
    """The folder holds one run's complete set: results.json lists charts that exist, no staging."""
    doc = json.loads((out / "results.json").read_text())
    charts = [entry["chart"] for entry in doc["objects"].values()]
    assert charts and all((out / c).stat().st_size > 0 for c in charts)
    assert (out / "results.csv").stat().st_size > 0
    assert not list(out.glob(STAGING_PREFIX + "*"))
    return doc


def _check_blend(bpy, path):
    from greenflux.bridge.blend_save import check_blend_file
    bpy.ops.wm.read_factory_settings(use_empty=True)  # Blender lists only files other than the open one
    check_blend_file(path)  # raises if cut short


@pytest.fixture
def plane(blender, tmp_path):
    blend = _black_plane_blend(blender, tmp_path / "plane.blend")
    return blend, _digest(blend)


@pytest.fixture
def previous_reports(plane, tmp_path):
    """A complete set of reports from an earlier run, in ``out``."""
    out = tmp_path / "out"
    done = _run_cli(plane[0], "--photons", 8_000, "--out", out, "--quiet")
    assert done.returncode == 0, done.stderr
    return out, {p.name: p.read_bytes() for p in out.iterdir() if not p.name.startswith(".")}


def test_ctrl_c_during_start_up_exits_130_with_one_line_and_nothing_written(plane, tmp_path):
    """Real timing: SIGINT at several moments while bpy loads, GreenFlux registers and the file opens
    (once a segmentation fault, or swallowed by Blender's start-up scripts and run to the end)."""
    blend, digest = plane
    for delay_s in (0.2, 0.5, 0.8, 1.1, 1.4):
        out = tmp_path / f"out-{delay_s}"
        process = subprocess.Popen([sys.executable, "-m", "greenflux", "run", str(blend), "--photons", "2000000",
                                    "--out", str(out), "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                   text=True)
        time.sleep(delay_s)
        process.send_signal(signal.SIGINT)
        stdout, stderr = process.communicate(timeout=RUN_TIMEOUT_S)
        if process.returncode == 0:
            continue  # the run had finished (a fast machine): nothing to check at this delay
        assert process.returncode == 130, (delay_s, process.returncode, stderr[-2000:])
        assert "Traceback" not in stderr, stderr
        messages = _messages(stderr)
        assert len(messages) == 1 and "interrupted during" in messages[0], messages
        if "start-up" in messages[0]:
            assert not out.exists()
        assert _digest(blend) == digest


def test_ctrl_c_at_start_up_held_until_safe(plane, tmp_path):
    blend, digest = plane
    done = _run_interrupted_at("start-up", 0, blend, "--out", tmp_path / "out", "--save", "--quiet")
    assert done.returncode == 130, done.stderr
    assert _messages(done.stderr) == ["greenflux run: interrupted during start-up; nothing written"]
    assert not (tmp_path / "out").exists() and _digest(blend) == digest


def test_ctrl_c_while_tracing_writes_partial_reports_marked_incomplete(plane, previous_reports):
    blend, digest = plane
    out, _ = previous_reports
    done = _run_interrupted_at("tracing", 3, blend, "--photons", 400_000, "--out", out, "--save", "--quiet")
    assert done.returncode == 130, done.stderr
    doc = _reports_whole(out)
    assert doc["partial"] is True and doc["photons"] < 400_000
    assert "interrupted" in (out / MARKER).read_text()
    assert _digest(blend) == digest  # never saved from a partial trace


def test_ctrl_c_while_writing_reports_leaves_the_previous_set(plane, previous_reports):
    blend, digest = plane
    out, before = previous_reports
    done = _run_interrupted_at("writing reports", 0, blend, "--photons", 8_000, "--seed", 9, "--out", out, "--save")
    assert done.returncode == 130, done.stderr
    after = {p.name: p.read_bytes() for p in out.iterdir() if not p.name.startswith(".")}
    assert after == before and not (out / MARKER).exists()
    assert _digest(blend) == digest


def test_ctrl_c_while_saving_finishes_a_verified_save(blender, plane, tmp_path):
    blend, digest = plane
    out = tmp_path / "out"
    done = _run_interrupted_at("saving the .blend", 0, blend, "--photons", 8_000, "--out", out, "--save", "--quiet")
    assert done.returncode == 130, done.stderr
    assert _messages(done.stderr)[-1].endswith("the .blend was saved whole")
    assert _digest(blend) != digest
    _check_blend(blender, blend)
    _reports_whole(out)
    blender.ops.wm.open_mainfile(filepath=str(blend))
    assert json.loads(blender.context.scene.greenflux.result_json)["photons"] == 8_000


@pytest.fixture
def small_disk(tmp_path):
    """A 200 KiB tmpfs (skips where mounting is not allowed, except under CI)."""
    mount = tmp_path / "disk"
    mount.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=200k", "tmpfs", str(mount)], capture_output=True,
                          text=True)
    if done.returncode != 0:
        if os.environ.get("CI"):
            pytest.fail(f"CI must run the full-disk cases, but mount failed: {done.stderr.strip()}")
        pytest.skip(f"full-disk case: cannot mount a tmpfs here ({done.stderr.strip()})")
    try:
        yield mount
    finally:
        subprocess.run(["umount", "-l", str(mount)], check=False)


def _fill(folder, leave_bytes):
    """Fill the file system of ``folder`` up to ``leave_bytes`` free."""
    free = os.statvfs(folder).f_bavail * os.statvfs(folder).f_frsize
    (folder / "filler").write_bytes(b"\0" * max(free - leave_bytes, 0))


def test_save_on_a_full_disk_exits_1_and_leaves_the_blend_byte_identical(plane, small_disk, tmp_path):
    blend = small_disk / "t.blend"
    blend.write_bytes(plane[0].read_bytes())
    _fill(small_disk, 40 * 1024)  # room for the reports' neighbours, not for a second .blend
    done = _run_cli(blend, "--photons", 8_000, "--out", tmp_path / "out", "--save", "--quiet")
    assert done.returncode == 1, done.stdout + done.stderr
    message = _messages(done.stderr)
    assert len(message) == 1 and "not saved" in message[0] and "unchanged" in message[0], message
    assert _digest(blend) == plane[1]
    assert sorted(p.name for p in small_disk.iterdir()) == ["filler", "t.blend"]  # no half-written copy
    _reports_whole(tmp_path / "out")


def _with_second_object(bpy, blend, path):
    """``blend`` with a second measured object (a black plane above the first): one more chart."""
    bpy.ops.wm.open_mainfile(filepath=str(blend))
    plane = bpy.data.objects[PLANE]
    twin = plane.copy()
    twin.name, twin.location = "Second plane", (0.0, 0.0, 0.5)
    twin.scale = (0.3, 0.3, 1.0)
    bpy.context.scene.collection.objects.link(twin)
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    return path


def test_reports_on_a_full_disk_exit_1_and_leave_the_previous_set(blender, plane, small_disk, tmp_path):
    """The second run reports one object more than the first, on a disk without room for its chart:
    the new results.json must not end up beside the old charts, nor a chart cut short."""
    two = _with_second_object(blender, plane[0], tmp_path / "two.blend")
    out = small_disk / "out"
    first = _run_cli(plane[0], "--photons", 8_000, "--out", out, "--quiet")
    assert first.returncode == 0, first.stderr
    before = {p.name: p.read_bytes() for p in out.iterdir() if not p.name.startswith(".")}
    _fill(small_disk, 4 * 1024)
    done = _run_cli(two, "--photons", 8_000, "--out", out, "--quiet")
    assert done.returncode == 1, done.stdout + done.stderr
    assert "No space left" in done.stderr and "Traceback" not in done.stderr
    after = {p.name: p.read_bytes() for p in out.iterdir() if not p.name.startswith(".")}
    assert after == before and not list(out.glob(STAGING_PREFIX + "*"))


@pytest.mark.parametrize("compress", [True, False])
def test_the_save_check_refuses_every_cut_short_copy(blender, tmp_path, compress):
    """bridge.blend_save.check_blend_file on a whole .blend and on copies cut at 40 points, down to
    the last byte (Blender's own reader accepts some of those: the ENDB check catches them)."""
    from greenflux.bridge.blend_save import check_blend_file
    whole = _black_plane_blend(blender, tmp_path / "whole.blend")
    blender.ops.wm.save_as_mainfile(filepath=str(whole), compress=compress)
    blender.ops.wm.read_factory_settings(use_empty=True)
    data = whole.read_bytes()
    check_blend_file(whole)
    cut = tmp_path / "cut.blend"
    for size in sorted({*range(0, len(data), max(len(data) // 40, 1)), len(data) - 1}):
        cut.write_bytes(data[:size])
        if compress and size >= len(data) - 64:
            # the last bytes of a compressed file can be zstd's frame checksum or seek table, which
            # decompression does not need: such a copy is whole, and Blender reads it
            continue
        with pytest.raises(ValueError):
            check_blend_file(cut)
