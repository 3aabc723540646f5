"""Batch-range runs: trace some batches of a planned run here, merge every batch's tallies anywhere.

A fixed-photon run of B batches is a list of independent pieces: batch b traces the photons with
global indices from the sum of the earlier batches' sizes on, with the Sobol' scramble key of
(seed, b), and its tallies are exact 64-bit integers (shaders/tally.glsl). So any process with the
same scene and settings traces batch b to the same integers, and adding all B batches' integers
to the statistics in batch order (TraceAccumulator.add_batch, gpu/accumulator.py: no GL context
needed) reproduces the one-process result bit for bit: same absorbed spectra, standard errors,
ledger and sensor figures. Bit for bit assumes one kind of device and driver: two different GPUs
may round a ray test differently.

Target-accuracy runs (a target error or a time limit) decide after each batch whether to go on,
from the batches so far; they are not split.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass

import numpy as np

from ..core.errors import InputError
from ..core.results.result import TraceResult
from ..core.geometry.scene import Scene
from ..core.settings import TraceSettings
from .accumulator import TraceAccumulator
from .trace_job import TraceJob

# One GL context per process (gpu/context.py); a worker running tasks on several threads takes
# turns on it rather than making it current on two threads at once.
GL_LOCK = threading.Lock()


@dataclass(frozen=True, eq=False)
class BatchTallies:
    """Raw tallies of batches ``first`` .. ``stop - 1`` of the run ``settings`` plans: ``counts[i]``
    is batch ``first + i``'s uint64 counts per tally binding (BatchTracer.trace_batch). ``trace_s``:
    seconds the batches took to trace; ``compile_s``, ``device`` and ``memory`` (GPU bytes) as in
    a TraceResult, from the process that traced them."""

    settings: TraceSettings
    first: int
    counts: tuple
    trace_s: float
    compile_s: float
    device: str
    memory: dict

    @property
    def stop(self) -> int:
        return self.first + len(self.counts)


def check_splittable(settings: TraceSettings):
    """InputError for a run that cannot be split into batch ranges (a target-accuracy run)."""
    if settings.progressive:
        raise InputError("a target-accuracy run (target_error or time_limit) stops on the error of the batches "
                         "traced so far, so it cannot be split across processes: give a fixed photon count, "
                         "or trace it in one process with gf.trace")


def trace_batches(scene: Scene, settings: TraceSettings, first: int, stop: int, context=None) -> BatchTallies:
    """Trace batches ``first`` .. ``stop - 1`` (0-based, ``stop`` excluded) of the run planned by
    ``settings`` in this process and return their raw tallies (see the module docstring)."""
    check_splittable(settings)
    if not (isinstance(first, int) and isinstance(stop, int) and 0 <= first < stop <= settings.batches):
        raise InputError(f"batch range {first!r}..{stop!r} must lie within the run's {settings.batches} batches "
                         "(0 <= first < stop <= batches)")
    with GL_LOCK, TraceJob(scene, settings, context) as job:
        t0 = time.perf_counter()
        counts = tuple(job.trace_batch(b) for b in range(first, stop))
        return BatchTallies(settings, first, counts, time.perf_counter() - t0, job.compile_s, job.device,
                            dict(job.memory))


def merge_batches(scene: Scene, settings: TraceSettings, parts) -> TraceResult:
    """The result of the whole run from ``parts`` (BatchTallies, in any order) that together hold
    every batch exactly once: their tallies are added in batch order, so the result equals the
    one-process ``gf.trace`` with the same settings bit for bit. Needs no GL context.

    ``timings``: ``trace_s`` is the parts' trace seconds added up (device time), ``compile_s``
    the longest compile; ``device`` names the devices that traced (one line when all were alike)."""
    check_splittable(settings)
    parts = sorted(parts, key=lambda p: p.first)
    _check_cover(settings, parts)
    job = TraceAccumulator(scene, settings)
    for part in parts:
        for i, counts in enumerate(part.counts):
            _check_layout(job, part.first + i, counts)
            job.add_batch(counts)
    job.trace_s = sum(p.trace_s for p in parts)
    job.compile_s = max(p.compile_s for p in parts)
    job.device = " / ".join(dict.fromkeys(p.device for p in parts))
    job.memory = max((p.memory for p in parts), key=lambda m: m.get("total", 0))
    job.gpu_bytes = job.memory.get("total", 0)
    return job.result()


def split_batches(batches: int, pieces: int) -> list[tuple[int, int]]:
    """``pieces`` contiguous (first, stop) ranges covering 0 .. batches - 1, as equal as integers
    allow (fewer when there are fewer batches)."""
    pieces = max(1, min(int(pieces), batches))
    base, extra = divmod(batches, pieces)
    out, first = [], 0
    for i in range(pieces):
        stop = first + base + (1 if i < extra else 0)
        out.append((first, stop))
        first = stop
    return out


def _check_cover(settings: TraceSettings, parts: list):
    if not parts:
        raise InputError("merge_batches needs at least one BatchTallies")
    expected = 0
    for part in parts:
        if part.settings != settings:
            raise InputError(f"batches {part.first}..{part.stop - 1} were traced with other settings "
                             f"({part.settings}) than the run being merged ({settings})")
        if part.first != expected:
            what = "missing" if part.first > expected else "given twice"
            lo, hi = sorted((expected, part.first))
            raise InputError(f"batches {lo}..{hi - 1} are {what}: every batch of the run must be merged once")
        expected = part.stop
    if expected != settings.batches:
        raise InputError(f"batches {expected}..{settings.batches - 1} are missing: every batch must be merged once")


def _check_layout(job: TraceAccumulator, batch: int, counts: dict):
    """The tallies must have this scene's layout (the same objects, faces, sensors and channels)."""
    got = {b: np.asarray(c).shape for b, c in counts.items()}
    want = {b: (n,) for b, n in job.plan.tally_sizes.items()}
    if got != want:
        raise InputError(f"tallies of batch {batch} do not fit this scene (tally sizes {got}, expected {want}): "
                         "merge with the scene the batches were traced from")
    for b, c in counts.items():
        if np.asarray(c).dtype != np.uint64:
            raise InputError(f"tallies of batch {batch}, binding {b}: expected uint64 counts, got {c.dtype}")
