"""core.results.file_set and core.interrupts: a set of report files replaced as one step, with real
signals sent in the middle of a commit and real failures while staging."""

import json
import multiprocessing
import os
import signal

import pytest

from greenflux.core.results import file_set as fs
from greenflux.core.results.file_set import MANIFEST, MARKER, file_set, is_incomplete, previous_files
from greenflux.core.interrupts import held_interrupts


def _write_set(folder, run, names=("results.json", "results.csv", "a.png"), incomplete=None):
    with file_set(folder, incomplete=incomplete) as stage:
        for name in names:
            (stage / name).write_text(f"{run}\n")


def _visible(folder):
    return sorted(p.name for p in folder.iterdir() if not p.name.startswith("."))


def test_a_set_replaces_the_previous_one_and_leaves_other_files(tmp_path):
    _write_set(tmp_path, "first", names=("results.json", "old-object.png"))
    (tmp_path / "notes.txt").write_text("mine\n")
    _write_set(tmp_path, "second")
    assert _visible(tmp_path) == ["a.png", "notes.txt", "results.csv", "results.json"]
    assert all((tmp_path / n).read_text() == "second\n" for n in previous_files(tmp_path))
    assert (tmp_path / "notes.txt").read_text() == "mine\n" and not is_incomplete(tmp_path)
    assert json.loads((tmp_path / MANIFEST).read_text())["files"] == ["a.png", "results.csv", "results.json"]


def test_a_failure_while_staging_leaves_the_previous_set(tmp_path):
    _write_set(tmp_path, "first")
    with pytest.raises(OSError, match="disk full"):
        with file_set(tmp_path) as stage:
            (stage / "results.json").write_text("second\n")
            raise OSError(28, "disk full")
    assert _visible(tmp_path) == ["a.png", "results.csv", "results.json"]
    assert {(tmp_path / n).read_text() for n in _visible(tmp_path)} == {"first\n"}
    assert not list(tmp_path.glob(fs.STAGING_PREFIX + "*")) and not is_incomplete(tmp_path)


def test_ctrl_c_in_the_middle_of_a_commit_waits_until_the_set_is_whole(tmp_path, monkeypatch):
    _write_set(tmp_path, "first")
    replace, calls = os.replace, []

    def replace_then_interrupt(src, dst):
        calls.append(dst)
        if len(calls) == 2:  # one file of the new set moved in, two to go: a real SIGINT now
            os.kill(os.getpid(), signal.SIGINT)
        replace(src, dst)

    monkeypatch.setattr(fs.os, "replace", replace_then_interrupt)
    with pytest.raises(KeyboardInterrupt):
        _write_set(tmp_path, "second")
    assert len(calls) == 4  # three files and the manifest: the commit finished before the interrupt
    assert {(tmp_path / n).read_text() for n in _visible(tmp_path)} == {"second\n"}
    assert not is_incomplete(tmp_path)


def test_a_commit_cut_off_by_a_crash_is_marked_incomplete(tmp_path, monkeypatch):
    _write_set(tmp_path, "first")
    replace = os.replace

    def crash_on_the_second(src, dst, calls=[]):
        calls.append(dst)
        if len(calls) == 2:
            raise SystemExit("power cut")  # what SIGKILL would leave: stop in the middle
        replace(src, dst)

    monkeypatch.setattr(fs.os, "replace", crash_on_the_second)
    with pytest.raises(SystemExit):
        _write_set(tmp_path, "second")
    assert is_incomplete(tmp_path) and "did not finish" in (tmp_path / MARKER).read_text()


def test_partial_results_are_committed_marked_incomplete_and_the_next_set_clears_the_mark(tmp_path):
    _write_set(tmp_path, "partial", incomplete="Partial results: interrupted after 2000 photons")
    assert is_incomplete(tmp_path) and "2000 photons" in (tmp_path / MARKER).read_text()
    _write_set(tmp_path, "whole")
    assert not is_incomplete(tmp_path)


def test_abandoned_staging_folders_of_dead_runs_are_removed(tmp_path):
    child = multiprocessing.get_context("spawn").Process(target=int)
    child.start()
    child.join()
    dead = tmp_path / f"{fs.STAGING_PREFIX}{child.pid}-deadbeef"
    dead.mkdir()
    (dead / "results.json").write_text("{}")
    _write_set(tmp_path, "next")
    assert not dead.exists()


def _commit_many(folder, run, times):
    for _ in range(times):
        _write_set(folder, run, names=[f"f{i}.txt" for i in range(6)])


def test_concurrent_runs_to_one_folder_leave_one_runs_whole_set(tmp_path):
    ctx = multiprocessing.get_context("spawn")
    runs = [ctx.Process(target=_commit_many, args=(tmp_path, f"run{k}", 40)) for k in range(3)]
    for p in runs:
        p.start()
    for p in runs:
        p.join(60)
        assert p.exitcode == 0
    contents = {(tmp_path / f"f{i}.txt").read_text() for i in range(6)}
    assert len(contents) == 1 and not is_incomplete(tmp_path)
    assert not list(tmp_path.glob(fs.STAGING_PREFIX + "*"))


def test_held_interrupts_deliver_sigint_once_the_block_ends():
    reached = []
    with pytest.raises(KeyboardInterrupt):
        with held_interrupts() as pending:
            os.kill(os.getpid(), signal.SIGINT)
            reached.append("after the signal")
            assert pending.signals == [signal.SIGINT]
    assert reached == ["after the signal"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
