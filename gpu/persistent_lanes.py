"""Persistent lanes: how many workgroups a dispatch starts when each lane traces many photons.

With ``PERSISTENT_LANES`` (shaders/trace.comp) a lane that finishes a photon starts the next one
of the dispatch (index + lanes) in the same loop, instead of idling until the longest path of its
SIMD group ends; the dispatch then starts a fixed number of workgroups, not one lane per photon.
On llvmpipe (8 lanes per SIMD step, one workgroup at a time per thread) a few workgroups per
thread keep every thread busy: 1.1-1.3× on the paper's complex scene (PERFORMANCE.md). It needs a
device without a loop limit (Mesa ≥ 25: before it, llvmpipe ends an invocation's loops after
65 535 iterations in all, which many photons per lane would reach). On GPUs it stays off: they
need tens of thousands of lanes in flight, which the pacer's dispatch sizes give already, and it is
untested there (no GPU lent). ``GREENFLUX_LANE_GROUPS=N`` sets the workgroups (0: off), for
same-run comparisons.
"""

from __future__ import annotations

import os

from .mesa_runtime import has_loop_limit

GROUPS_PER_THREAD = 4
LANE_GROUPS_ENV = "GREENFLUX_LANE_GROUPS"


def lane_groups(device: str) -> int:
    """Workgroups per persistent-lanes dispatch on ``device`` (its description line), or 0 for one
    photon per invocation."""
    asked = os.environ.get(LANE_GROUPS_ENV, "").strip()
    if asked:
        try:
            groups = int(asked)
        except ValueError:
            raise ValueError(f"{LANE_GROUPS_ENV}={asked!r}: give a number of workgroups (0: off)") from None
        if groups < 0:
            raise ValueError(f"{LANE_GROUPS_ENV}={asked!r}: give a number of workgroups (0: off)")
        return groups
    if "llvmpipe" not in device or has_loop_limit(device):
        return 0
    threads = os.environ.get("LP_NUM_THREADS", "").strip()  # llvmpipe's own thread count setting
    threads = int(threads) if threads.isdigit() and int(threads) > 0 else os.cpu_count() or 1
    return GROUPS_PER_THREAD * threads
