"""What a trace will take, before it commits to it: GPU bytes, host bytes and time (issue 12 item 9).

GPU bytes are exact: a job's buffers are its packed arrays and tallies, and :func:`gpu_memory`
sizes them from the same arrays before anything is uploaded (``res.memory`` then reports the
buffers made, by the same function). Host bytes are a model of what the trace allocates with
numpy, checked against tracemalloc in tests/gpu/test_trace_estimate.py: the packed scene the job
keeps, the batch statistics (four float64 arrays per figure: sums, shifts, deviations and their
squares, core/results/batch_stats.py) and one batch's read-back and figures while it is added; before
them, the packing and BVH build (about ``PACKING_BYTES_PER_TRIANGLE``). Per-face figures are
per bucket, so a 10^6-face grey mesh with 100 buckets needs about 5.6 GiB on the host (the issue
measured 6.3 GiB of process memory) where its GPU buffers, per channel, take 85 MiB. Time is photons over the speed the job measures: from its
first dispatches on, a run projected to take longer than ``long_trace_s`` warns once.

The memory check refuses (InputError, before any upload) a trace whose host bytes exceed the
memory available (``host_limit``, else ``GREENFLUX_HOST_MEMORY_BYTES``, else the system's
available memory), or whose GPU bytes exceed what the device reports free. A software renderer
(llvmpipe) keeps its buffers in host memory, so there they count against the host.
"""

from __future__ import annotations

import ctypes
import dataclasses
import math
import os
import sys
from dataclasses import dataclass

from ..core.errors import InputError
from ..core.spectra.spectrum import SpectralGrid
from .contract import BINDING

LONG_TRACE_S = 300.0  # a projected trace above this (a few minutes) warns
HOST_LIMIT_ENV = "GREENFLUX_HOST_MEMORY_BYTES"
# Peak of packing and the BVH build per triangle (tracemalloc: 400-550 B for 2e4-1e6 triangles,
# depending on the geometry; the larger end, so that the packing phase is not underestimated).
PACKING_BYTES_PER_TRIANGLE = 540
LEDGER_ROWS = 7  # len(core.results.result.LEDGER_TERMS), not imported: the panels import this module
HOST_PARTS = {"statistics": "figures and their errors", "batch": "one batch being added", "scene": "packed scene"}
SOFTWARE_RENDERERS = ("llvmpipe", "softpipe", "swrast", "SwiftShader")
# GPU buffers by what they hold (binding points: gpu/contract.py).
MEMORY_COMPONENTS = {"bvh_nodes": (BINDING.BVH_NODES,), "triangles": (BINDING.TRIANGLES,),
                     "triangle_info": (BINDING.TRI_INFO, BINDING.TRI_MATERIAL),
                     "lamps": (BINDING.LAMPS, BINDING.LAMP_CDF, BINDING.DIRECTION_TABLES),
                     "optics": (BINDING.OPTICS,), "spectral_tables": (BINDING.SPECTRAL_TABLE,),
                     "sensors": (BINDING.SENSOR_GEOMETRY, BINDING.DIRECT_LIGHT), "instances": (BINDING.INSTANCES,),
                     "resume": (BINDING.RESUME,)}
TALLY_COMPONENTS = {"object_tallies": BINDING.OBJECT_TALLY, "face_tallies": BINDING.FACE_TALLY,
                    "ledger": BINDING.LEDGER_TALLY, "sensor_tallies": BINDING.SENSOR_TALLY}


class LongTraceWarning(UserWarning):
    """A trace projected to run longer than its ``long_trace_s`` (from the speed measured)."""


def gpu_memory(input_bytes: dict[int, int], tally_bytes: dict[int, int]) -> dict:
    """GPU bytes per component of a job, and their ``total``: ``input_bytes`` and ``tally_bytes``
    map bindings to buffer sizes."""
    out = {name: sum(input_bytes.get(b, 0) for b in bindings) for name, bindings in MEMORY_COMPONENTS.items()}
    out.update({name: tally_bytes.get(b, 0) for name, b in TALLY_COMPONENTS.items()})
    listed = {b for bindings in MEMORY_COMPONENTS.values() for b in bindings}
    out["other"] = sum(n for b, n in input_bytes.items() if b not in listed) + \
        sum(n for b, n in tally_bytes.items() if b not in TALLY_COMPONENTS.values())
    out["total"] = sum(out.values())
    return out


def statistics_elements(rows: int, faces: int, buckets: int, plant: int, cells: int = 0,
                        sensors: int = 0) -> dict[str, int]:
    """float64 elements of each figure a batch adds to the statistics (gpu/accumulator.py
    _accumulate): per object row, face row and sensor cell, per bucket, their totals and plant
    figures, and the ledger."""
    out = {"object": rows * buckets, "object_total": rows, "face": faces * buckets, "face_total": faces,
           "ledger": LEDGER_ROWS * buckets, "ledger_total": LEDGER_ROWS, "object_plant": rows * plant,
           "face_plant": faces * plant}
    if sensors:
        out.update({"sensor": cells * buckets, "sensor_whole": sensors * buckets, "sensor_plant": cells * plant,
                    "sensor_whole_plant": sensors * plant, "sensor_total": cells, "sensor_whole_total": sensors})
    return out


def host_memory(elements: dict[str, int], tally_slots: dict[int, int], channel_rows: int, scene_bytes: int,
                triangles: int) -> dict:
    """Host bytes of a trace (model, module docstring): ``scene`` (packed arrays kept),
    ``statistics`` (4 float64 arrays per figure), ``batch`` (one batch added: its uint64
    read-back, the float64 copies of the ``channel_rows`` × channels tallies, its figures and the
    two temporaries of the largest figure's update; or the read-back of the largest tally, five
    copies of it, if that is more), ``packing`` (before all these) and ``total``, the larger of
    ``packing`` and the sum of the others."""
    figures = sum(elements.values())
    slots = sum(tally_slots.values())
    adding = slots + channel_rows + figures + 2 * max(elements.values(), default=0)
    reading = slots + 4 * max(tally_slots.values(), default=0)
    out = {"scene": int(scene_bytes), "statistics": 4 * 8 * figures, "batch": 8 * max(adding, reading),
           "packing": PACKING_BYTES_PER_TRIANGLE * int(triangles)}
    out["total"] = max(out["packing"], out["scene"] + out["statistics"] + out["batch"])
    return out


@dataclass(frozen=True)
class TraceLayout:
    """The sizes a trace's memory follows (gpu/trace_plan.py TracePlan.layout): result rows per
    object, face and sensor cell, spectral buckets and GPU channels, tally slots and input
    buffers per binding, triangles, and the per-face objects as (face rows, name)."""

    object_rows: int
    face_rows: int
    cell_rows: int
    sensors: int
    grid: SpectralGrid
    channels: int
    channel_per_bucket: bool  # "full"/"sampled": a GPU channel per bucket; "grey": per lamp spectrum
    plant_figures: int
    tally_slots: dict
    input_bytes: dict
    triangles: int
    per_face: tuple = ()

    def gpu(self) -> dict:
        return gpu_memory(self.input_bytes, {b: 8 * n for b, n in self.tally_slots.items()})

    def host(self) -> dict:
        elements = statistics_elements(self.object_rows, self.face_rows, self.grid.n_buckets, self.plant_figures,
                                       self.cell_rows, self.sensors)
        rows = (self.object_rows + self.face_rows + self.cell_rows) * self.channels
        return host_memory(elements, self.tally_slots, rows, sum(self.input_bytes.values()), self.triangles)

    def changed(self, grid: SpectralGrid | None = None, face_rows: int | None = None) -> "TraceLayout":
        """The layout with another grid (a channel per bucket follows it) or ``face_rows``."""
        grid = grid or self.grid
        channels = grid.n_buckets if self.channel_per_bucket else self.channels
        faces = self.face_rows if face_rows is None else face_rows
        slots = {**self.tally_slots, 7: self.object_rows * channels, 8: max(1, faces * channels)}
        if 13 in slots:
            slots[13] = self.cell_rows * channels
        return dataclasses.replace(self, grid=grid, channels=channels, face_rows=faces, tally_slots=slots)


def what_fits(layout: TraceLayout, device: str, host_limit=None, gpu_free=None) -> str:
    """The settings under which a trace of ``layout`` would fit in memory, in words, or ""."""
    if _fits(layout, device, host_limit, gpu_free):
        return ""
    tips, grid = [], layout.grid
    span = grid.end_nm - grid.start_nm
    # The finest whole-nm bucket width that fits (fewer buckets: smaller figures), if any does.
    for width in range(math.ceil(grid.width_nm), 101):
        if not (span / width).is_integer() or width == grid.width_nm:
            continue
        coarser = SpectralGrid(grid.start_nm, grid.end_nm, width)
        if _fits(layout.changed(grid=coarser), device, host_limit, gpu_free):
            tips.append(f"a bucket width of {width} nm ({coarser.n_buckets} buckets instead of {grid.n_buckets})")
            break
    if layout.per_face and _fits(layout.changed(face_rows=0), device, host_limit, gpu_free):
        names = ", ".join(f"{name!r} ({count:,} faces)" for count, name in sorted(layout.per_face, reverse=True)[:3])
        tips.append(f"measuring per object instead of per face (per_face=False on {names})")
    return f"It would fit with {' or '.join(tips)}." if tips else ""


def _fits(layout: TraceLayout, device: str, host_limit, gpu_free) -> bool:
    available, _ = available_host_bytes(host_limit)
    gpu = layout.gpu()["total"]
    host = layout.host()["total"] + (gpu if is_software_renderer(device) else 0)
    return (available is None or host <= available) and (gpu_free is None or gpu <= gpu_free)


def is_software_renderer(device: str) -> bool:
    return any(name in device for name in SOFTWARE_RENDERERS)


def available_host_bytes(limit: int | None = None) -> tuple[int | None, str]:
    """(bytes, where the figure comes from): ``limit`` if given, else the environment's
    GREENFLUX_HOST_MEMORY_BYTES, else the memory the system has available (Linux MemAvailable,
    Windows' available physical memory, else free pages); (None, ...) where none is known."""
    if limit is not None:
        return int(limit), "the given host_memory_limit"
    if os.environ.get(HOST_LIMIT_ENV):
        try:
            return int(float(os.environ[HOST_LIMIT_ENV])), HOST_LIMIT_ENV
        except ValueError:
            raise InputError(f"{HOST_LIMIT_ENV} must be a number of bytes, got {os.environ[HOST_LIMIT_ENV]!r}") from None
    try:
        with open("/proc/meminfo") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024, "MemAvailable"
    except OSError:
        pass
    if sys.platform == "win32":
        return _windows_available(), "available physical memory"
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"), "free memory"
    except (ValueError, OSError, AttributeError):
        return None, "unknown"


def _windows_available() -> int | None:
    class MemoryStatus(ctypes.Structure):  # MEMORYSTATUSEX
        _fields_ = [("length", ctypes.c_ulong), ("load", ctypes.c_ulong)] + \
                   [(name, ctypes.c_ulonglong) for name in ("total", "available", "total_page", "available_page",
                                                             "total_virtual", "available_virtual", "extended")]
    status = MemoryStatus()
    status.length = ctypes.sizeof(status)
    return int(status.available) if ctypes.windll.kernel32.GlobalMemoryStatusEx(ctypes.byref(status)) else None


def mib(n: float) -> str:
    """Bytes in GiB, MiB or KiB, e.g. "85.2 MiB"."""
    if n >= 2**30:
        return f"{n / 2**30:.2f} GiB"
    return f"{n / 2**20:.1f} MiB" if n >= 2**20 else f"{n / 2**10:.1f} KiB"


def duration(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "an unknown time"
    for unit, size in (("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if seconds >= 2 * size:
            return f"{seconds / size:.3g} {unit}"
    return f"{seconds:.3g} s"


@dataclass(frozen=True)
class TraceEstimate:
    """What a trace needs: ``gpu`` and ``host`` bytes per part (each with a ``total``), and, once
    a speed is known, ``seconds`` for its ``photons`` at ``photons_per_s``."""

    gpu: dict
    host: dict
    photons: int
    photons_per_s: float | None = None
    seconds: float | None = None

    def summary(self) -> str:
        time = (f"about {duration(self.seconds)} at {self.photons_per_s:.3g} photons/s" if self.seconds is not None
                else "time unknown until the first dispatches have run")
        return f"GPU {mib(self.gpu['total'])}, host {mib(self.host['total'])}, {time}"


def check_memory(estimate: TraceEstimate, device: str, *, host_limit: int | None = None,
                 gpu_free: int | None = None, gpu_source: str = "reports", fits: str = ""):
    """Refuse (InputError) a trace whose host or GPU bytes exceed what is available (``gpu_free``
    as the device reports it, or ``gpu_source``); ``fits`` names the settings that would make it fit."""
    host, gpu = estimate.host["total"], estimate.gpu["total"]
    software = is_software_renderer(device)
    available, source = available_host_bytes(host_limit)
    needed = host + gpu if software else host
    if available is not None and needed > available:
        parts = ", ".join(f"{HOST_PARTS[k]} {mib(v)}" for k, v in estimate.host.items() if k in HOST_PARTS and v)
        on = f", and {mib(gpu)} of {device.split(' | ')[0]}'s buffers, which live there" if software else ""
        raise InputError(f"this trace needs about {mib(needed)} of host memory ({parts}; before them "
                         f"packing and the BVH build {mib(estimate.host['packing'])}{on}) but "
                         f"{mib(available)} is available ({source}): nothing was traced. {fits}".rstrip())
    if gpu_free is not None and gpu > gpu_free:
        parts = ", ".join(f"{k} {mib(v)}" for k, v in sorted(estimate.gpu.items(), key=lambda kv: -kv[1])
                          if k != "total" and v >= 0.01 * gpu)
        source = f"as {device.split(' | ')[0]} reports it" if gpu_source == "reports" else gpu_source
        raise InputError(f"this trace needs {mib(gpu)} of GPU memory ({parts}) but {mib(gpu_free)} is free "
                         f"({source}): nothing was traced. {fits}".rstrip())


def projected_seconds(settings, photons_per_s: float, elapsed_s: float = 0.0,
                      to_target_s: float = float("nan")) -> float:
    """Trace seconds a run is projected to take at ``photons_per_s``: its photons (the cap of a
    target run), or less with a time limit, or with a target error the seconds so far plus those
    still needed for it (``to_target_s``; nan before an error is known: then nan)."""
    seconds = settings.photons / photons_per_s
    if settings.time_limit is not None:
        seconds = min(seconds, settings.time_limit)
    if settings.target_error is not None:
        if math.isnan(to_target_s):
            return float("nan") if settings.time_limit is None else seconds
        seconds = min(seconds, elapsed_s + to_target_s)
    return seconds


def long_trace_message(settings, seconds: float, photons_per_s: float, device: str, threshold_s: float) -> str:
    shorten = "fewer photons"
    if settings.target_error is None:
        shorten += ", a target_error (stop once the error is small enough)"
    if settings.time_limit is None:
        shorten += ", a time_limit (s)"
    return (f"this trace is projected to take about {duration(seconds)}: {settings.photons:,} photons at "
            f"{photons_per_s:.3g} photons/s measured on {device.split(' | ')[0] or 'this device'}. "
            f"{shorten[0].upper()}{shorten[1:]} or a cut-off (roulette, min_power) shorten it; "
            f"long_trace_s (now {threshold_s:g} s) sets when this warns")
