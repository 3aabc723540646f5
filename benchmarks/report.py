"""Small helpers shared by the benchmark scripts: device line, memory, table printing."""

from __future__ import annotations

import os
import platform
import resource


def peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def machine_line(result) -> str:
    cpus = len(os.sched_getaffinity(0))
    return f"device: {result.device} | host: {platform.processor() or platform.machine()}, {cpus} CPU cores"


def table(headers: list[str], rows: list[list]) -> str:
    cells = [[str(h) for h in headers]] + [[c if isinstance(c, str) else f"{c:.4g}" for c in row] for row in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(headers))]
    lines = ["| " + " | ".join(c.rjust(w) for c, w in zip(r, widths)) + " |" for r in cells]
    lines.insert(1, "|" + "|".join("-" * (w + 2) for w in widths) + "|")
    return "\n".join(lines)
