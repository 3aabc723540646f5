"""What the last trace says about the next: its speed and memory, for the estimate beside the
Trace button and the question the Trace operator asks before a long trace (bpy-free).

The engine measures a trace's speed only once it runs (gpu/estimate.py); before that, the last
trace stored in the scene is the best guide: the same scene on the same device traces at about
the same photons per second, so the time of the next is its photons over that speed. It is a
rough figure, and labelled so: a changed scene, depth or device changes the speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..gpu.estimate import LONG_TRACE_S, duration, mib


@dataclass(frozen=True)
class Outlook:
    """``seconds``: the next trace's projected time (an upper bound for a target-error run);
    ``photons_per_s``, ``gpu_bytes`` and ``host_bytes``: what the last trace measured and used."""

    seconds: float
    photons_per_s: float
    gpu_bytes: int | None
    host_bytes: int | None
    upper_bound: bool

    @property
    def long(self) -> bool:
        """Above a few minutes (gpu.estimate.LONG_TRACE_S): the operator asks first."""
        return self.seconds > LONG_TRACE_S

    def lines(self) -> list[str]:
        """The estimate in words, e.g. ["≈ 4.2 min at the last trace's 3.1e+05 photons/s (rough)",
        "Last trace used GPU 85.0 MiB, host 1.20 GiB"]."""
        bound = "up to " if self.upper_bound else "≈ "
        out = [f"{bound}{duration(self.seconds)} at the last trace's {self.photons_per_s:.2g} photons/s (rough)"]
        used = [f"{what} {mib(n)}" for what, n in (("GPU", self.gpu_bytes), ("host", self.host_bytes)) if n]
        if used:
            out.append("Last trace used " + ", ".join(used))
        return out


def outlook(document: dict | None, photons: int, target_error: bool = False, time_limit_s: float = 0.0):
    """The Outlook of a trace of ``photons`` (the cap with ``target_error``) after the one
    ``document`` (the results document, core.results.result_document) describes, or None without a
    usable one."""
    if not isinstance(document, dict):
        return None
    traced, seconds = document.get("photons"), (document.get("timings") or {}).get("trace_s")
    if not traced or not seconds or not math.isfinite(seconds) or seconds <= 0.0:
        return None
    speed = traced / seconds
    projected = photons / speed
    limited = 0.0 < time_limit_s < projected  # the time limit ends it first
    memory = document.get("memory_bytes") or {}
    gpu, host = memory.get("gpu") or {}, memory.get("host") or {}
    return Outlook(time_limit_s if limited else projected, speed, gpu.get("total"), host.get("total"),
                   upper_bound=bool(target_error) or limited)
