"""Dispatch sizes paced against GPU watchdogs.

A desktop GPU that also drives a display resets a context whose command runs too long (Windows
TDR after 2 s; the issue's rule: no single dispatch over about 100 ms), and how long a dispatch
runs depends on the scene and the device, not only on its photon count. So each job measures
its dispatches (photons per second, to the end of the dispatch) and sizes the next one to take
about ``DISPATCH_TARGET_S``, starting small and growing at most fourfold per dispatch, never above
the user's ``dispatch_photons``; once dispatches of that cap take under a quarter of the target,
the job stops timing them (a wait per dispatch would then cost a fast GPU more than it tells:
dispatches of one job are alike). Photons are numbered globally and tallies are integer sums, so the
result is the same bit for bit whatever the dispatch sizes (tests/gpu/test_dispatch_pacing.py).
"""

from __future__ import annotations

DISPATCH_TARGET_S = 0.05      # seconds per dispatch aimed at: half the 100 ms ceiling
FIRST_DISPATCH_PHOTONS = 1 << 14
GROWTH = 4                    # a dispatch has at most this many times the photons of the last


class DispatchPacer:
    """Photons for the next dispatch of a job: about ``target_s`` seconds' worth at the speed
    measured so far, a multiple of ``group`` (photons per workgroup), within [group, limit]."""

    def __init__(self, limit: int, group: int, target_s: float = DISPATCH_TARGET_S):
        self.limit, self.group, self.target_s = int(limit), int(group), float(target_s)
        self.cap = self._fit(FIRST_DISPATCH_PHOTONS)
        self.longest_s = 0.0      # the longest dispatch timed
        self.dispatches = 0       # dispatches timed
        self.timing = True        # whether the next dispatch is to be timed (record called)

    def _fit(self, photons: float) -> int:
        photons = min(float(photons), float(self.limit))
        return max(self.group, int(photons) // self.group * self.group)

    def next(self, remaining: int) -> int:
        """Photons for the next dispatch, ``remaining`` still to trace in the batch."""
        return min(self.cap, remaining)

    def record(self, photons: int, seconds: float):
        """A dispatch of ``photons`` took ``seconds`` (to its end): size the next one."""
        self.longest_s = max(self.longest_s, seconds)
        self.dispatches += 1
        grown = GROWTH * max(photons, self.group)
        ideal = photons * self.target_s / seconds if seconds > 0.0 else grown
        self.cap = self._fit(min(ideal, grown))
        if photons == self.limit and seconds < 0.25 * self.target_s:
            self.timing = False
