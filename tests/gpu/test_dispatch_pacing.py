"""Dispatch pacing (gpu/dispatch_pacing.py): sizes follow the measured speed within their bounds,
and the traced result does not depend on them, bit for bit."""

import numpy as np
import pytest

from greenflux.core.settings import TraceSettings
from greenflux.gpu.dispatch_pacing import FIRST_DISPATCH_PHOTONS, GROWTH, DispatchPacer
from greenflux.gpu.trace_job import TraceJob
from greenflux.scenes.paper import complex_scene


def test_pacer_grows_at_most_fourfold_and_settles_on_the_target_time():
    pacer = DispatchPacer(limit=1 << 22, group=64, target_s=0.05)
    assert pacer.next(10**9) == FIRST_DISPATCH_PHOTONS
    sizes = []
    for _ in range(8):          # a device tracing 10^7 photons/s: 5 × 10^5 per 0.05 s
        n = pacer.next(10**9)
        sizes.append(n)
        pacer.record(n, n / 1e7)
    assert all(b <= GROWTH * a for a, b in zip(sizes, sizes[1:]))
    assert sizes[-1] == 500_000 // 64 * 64
    assert all(n % 64 == 0 for n in sizes)


def test_pacer_stops_timing_once_full_dispatches_are_quick():
    pacer = DispatchPacer(limit=1 << 16, group=64, target_s=0.05)
    while pacer.timing:
        n = pacer.next(10**9)
        pacer.record(n, n / 1e9)          # 65 536 photons in 66 µs: far under the target
        assert pacer.dispatches < 10
    assert pacer.next(10**9) == 1 << 16
    slow = DispatchPacer(limit=1 << 16, group=64, target_s=0.05)
    for _ in range(10):
        n = slow.next(10**9)
        slow.record(n, n / 1e6)           # 65 536 photons in 66 ms: keeps timing
    assert slow.timing


@pytest.mark.parametrize("seconds", [0.0, 1e-12, 1e6])
def test_pacer_stays_within_its_bounds(seconds):
    pacer = DispatchPacer(limit=4096, group=64)
    for _ in range(6):
        n = pacer.next(10**9)
        assert 64 <= n <= 4096 and n % 64 == 0
        pacer.record(n, seconds)
    assert pacer.next(100) <= 100


def _absorbed(job):
    while not job.done:
        job.run_batch()
    res = job.result()
    return res, np.concatenate([res.absorbed(n) for n in res.objects])


def test_result_does_not_depend_on_the_pacing():
    scene = complex_scene(cubes=50)
    settings = TraceSettings.make(40_000, seed=7)
    with TraceJob(scene, settings) as paced:
        res_a, a = _absorbed(paced)
        dispatches_a = paced.pacer.dispatches
    with TraceJob(scene, settings) as tiny:
        tiny.pacer = DispatchPacer(settings.dispatch_photons, 64, target_s=1e-5)
        res_b, b = _absorbed(tiny)
        dispatches_b = tiny.pacer.dispatches
    assert dispatches_b > dispatches_a
    np.testing.assert_array_equal(a, b)
    assert res_a.segments == res_b.segments
