"""Estimates before committing (issue 12 item 9): GPU and host memory before anything is uploaded,
a refusal naming the estimate, the memory available and what would fit, and a warning once the
speed measured projects a long trace (gpu/estimate.py).

Host bytes are checked against tracemalloc, which sees every numpy allocation but not the GL
driver's own (llvmpipe's buffers): the model covers what GreenFlux allocates. A first trace in
a process also imports colour-science and SciPy tables (~80 MiB, once); a warm-up trace keeps
that out of the measured peak.
"""

import os
import tracemalloc
import warnings

import numpy as np
import pytest

import greenflux as gf
from greenflux.core.results.result import LEDGER_TERMS
from greenflux.core.settings import TraceSettings
from greenflux.gpu import estimate
from greenflux.gpu.context import describe
from greenflux.gpu.estimate import HOST_LIMIT_ENV, LongTraceWarning
from greenflux.gpu.trace_job import TraceJob
from greenflux.scenes.primitives import box, grid_plane


def plane_scene(n=20, sensors=False, spectral_leaf=False):
    """A per-face ground of 2 n² faces, a crate, a point lamp; optionally a 30 × 30 sensor grid
    and a coloured material (then one channel per bucket on the GPU)."""
    scene = gf.Scene()
    v, f = grid_plane(4.0, 4.0, n, n)
    ground = gf.Material("leaf", reflectance=gf.Spectrum([300, 800], [0.1, 0.5])) if spectral_leaf else \
        gf.Material("soil", reflectance=0.3)
    scene.add_mesh("ground", v, f, ground, per_face=True)
    bv, bf = box((1.0, 1.0, 1.0), centre=(0.0, 0.0, 1.0))
    scene.add_mesh("crate", bv, bf, gf.Material("crate", reflectance=0.5))
    if sensors:
        scene.add_sensor("grid", *gf.sensor_grid(3.0, 3.0, 30, 30, height_m=0.5))
    scene.add_lamp(gf.PointLamp((0.0, 0.3, 2.0), power=100.0))
    return scene


def instanced_scene():
    scene = gf.Scene()
    v, f = grid_plane(1.0, 1.0, 6, 6)
    scene.add_prototype("tile", v, f, gf.Material("grey", reflectance=0.4))
    for i in range(5):
        m = np.eye(4)
        m[:3, 3] = (1.2 * i - 2.4, 0.0, 0.0)
        scene.add_instance(f"tile {i}", "tile", m, per_face=i % 2 == 0)
    scene.add_lamp(gf.PointLamp((0.0, 0.0, 2.0), power=10.0))
    return scene


SCENES = {"per face, grey": lambda: plane_scene(), "sensors, spectral": lambda: plane_scene(12, True, True),
          "instances": instanced_scene}


@pytest.mark.parametrize("name", SCENES)
def test_gpu_estimate_is_the_buffers_the_trace_makes(gl, name):
    """Before the upload, TraceJob.estimate() sizes the GPU buffers from the arrays it will upload;
    res.memory reports the buffers made: the two agree to the byte, per component."""
    settings = TraceSettings.make(photons=4_000, wavelengths=(400, 700, 10), batches=4)
    with TraceJob(SCENES[name](), settings) as job:
        before = job.estimate()
        assert before.seconds is None and before.photons_per_s is None  # nothing measured yet
        while not job.done:
            job.run_batch()
        res = job.result()
        assert job.memory == before.gpu and res.gpu_memory == before.gpu
        assert res.memory["total"] == job.gpu_bytes == before.gpu["total"]
        assert res.host_memory == before.host and res.memory["host_total"] == before.host["total"]
        # the statistics part of the model is exact: four float64 arrays per figure
        stats = job.stats
        held = sum(a.nbytes for table in (stats._sum, stats._shift, stats._dev, stats._dev_sq) for a in table.values())
        assert before.host["statistics"] == held
        after = job.estimate()
        assert after.photons_per_s > 0 and after.seconds > 0


@pytest.mark.parametrize("case", ["per-face figures", "sensors, spectral", "packing"])
def test_host_estimate_against_the_peak_tracemalloc_measures(gl, case):
    """The host model against the peak of what a real trace allocates (tracemalloc): within 10 %
    where the batch statistics dominate (per-face figures per bucket), and within a factor 1.5
    (an overestimate: the BVH build's peak varies with the geometry) where packing does."""
    gf.trace(plane_scene(2, sensors=True, spectral_leaf=True), photons=1_000, batches=2)  # imports, caches
    if case == "per-face figures":
        scene, grid, lo, hi = plane_scene(70), (300, 800, 5), 0.9, 1.1  # 9800 faces × 100 buckets
    elif case == "sensors, spectral":
        scene, grid, lo, hi = plane_scene(40, sensors=True, spectral_leaf=True), (300, 800, 5), 0.9, 1.1
    else:
        scene, grid, lo, hi = plane_scene(150), (300, 800, 100), 0.95, 1.5  # 45 000 faces × 5 buckets
    tracemalloc.start()
    try:
        res = gf.trace(scene, photons=8_000, wavelengths=grid, batches=4)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    host = res.host_memory
    assert set(host) == {"scene", "statistics", "batch", "packing", "total"}
    assert lo <= host["total"] / peak <= hi, (host, peak)


def test_a_trace_too_large_for_the_memory_given_is_refused_with_what_fits(gl):
    """With less host memory than the estimate (injected: no gigabytes are allocated), the trace
    is refused before anything is uploaded; the message names the estimate, the memory available
    and where that figure came from, and settings that fit. Those settings then trace."""
    scene = plane_scene(70)
    plan = gf.estimate_trace(scene, photons=4_000, wavelengths=(300, 800, 5), batches=4,  # no GL, no trace
                             device=describe(gl))
    needed, gpu = plan.host["total"], plan.gpu["total"]
    software = estimate.is_software_renderer(describe(gl))
    limit = needed // 3 + (gpu if software else 0)
    with pytest.raises(gf.InputError) as refused:
        gf.trace(scene, photons=4_000, wavelengths=(300, 800, 5), batches=4, host_memory_limit=limit)
    message = str(refused.value)
    assert "this trace needs about" in message and estimate.mib(needed + (gpu if software else 0)) in message
    assert f"but {estimate.mib(limit)} is available (the given host_memory_limit)" in message
    assert "nothing was traced" in message and "figures and their errors" in message
    assert "per_face=False on 'ground' (9,800 faces)" in message
    width = int(message.split("a bucket width of ")[1].split(" nm (")[0])
    assert f"a bucket width of {width} nm ({500 // width} buckets instead of 100)" in message
    res = gf.trace(scene, photons=4_000, wavelengths=(300, 800, width), batches=4, host_memory_limit=limit)
    assert res.host_memory["total"] + (gpu if software else 0) <= limit


def test_the_host_limit_can_come_from_the_environment(gl, monkeypatch):
    monkeypatch.setenv(HOST_LIMIT_ENV, "1e6")
    with pytest.raises(gf.InputError, match=rf"but {estimate.mib(1e6)} is available \({HOST_LIMIT_ENV}\)"):
        gf.trace(plane_scene(20), photons=2_000, batches=2)
    monkeypatch.setenv(HOST_LIMIT_ENV, "lots")
    with pytest.raises(gf.InputError, match=f"{HOST_LIMIT_ENV} must be a number of bytes, got 'lots'"):
        gf.trace(plane_scene(2), photons=2_000, batches=2)


def test_gpu_memory_beyond_what_the_device_has_free_is_refused(gl):
    scene = plane_scene(20)
    # (on a device with a loop limit the resume buffer of suspended photons is among the parts)
    with pytest.raises(gf.InputError, match=r"needs [\d.]+ KiB of GPU memory \((resume [\d.]+ KiB, )?triangles [\d.]+ KiB, bvh_nodes .*"
                                            r"but 9\.8 KiB is free \(the given gpu_memory_limit\): nothing was traced"):
        gf.trace(scene, photons=2_000, batches=2, gpu_memory_limit=10_000)


def test_software_renderer_buffers_count_against_host_memory(gl):
    """llvmpipe's buffers are host memory: there a limit between the host estimate and the host
    estimate plus the GPU bytes refuses; on a GPU it traces."""
    scene = plane_scene(20)
    plan = gf.estimate_trace(scene, photons=2_000, batches=2)
    limit = plan.host["total"] + plan.gpu["total"] // 2
    if estimate.is_software_renderer(describe(gl)):
        with pytest.raises(gf.InputError, match=r"buffers, which live there"):
            gf.trace(scene, photons=2_000, batches=2, host_memory_limit=limit)
    else:
        gf.trace(scene, photons=2_000, batches=2, host_memory_limit=limit)


def test_a_trace_projected_above_long_trace_s_warns_once_and_goes_on(gl):
    """The warning names the projected time, the speed measured and the settings that shorten a
    run; the trace then completes (a warning, not a refusal). (1 ms: any real trace is longer.)"""
    with pytest.warns(LongTraceWarning) as seen:
        res = gf.trace(plane_scene(4), photons=20_000, batches=8, long_trace_s=1e-3)
    assert len([w for w in seen if w.category is LongTraceWarning]) == 1
    message = str(seen[0].message)
    assert "projected to take about" in message and "20,000 photons at" in message and "photons/s" in message
    assert "Fewer photons, a target_error" in message and "a time_limit (s)" in message
    assert "long_trace_s (now 0.001 s)" in message
    assert res.photons == 20_000 and res.stop_reason == "photons"


def test_no_warning_when_the_time_limit_is_below_long_trace_s(gl):
    """A run whose time limit ends it before long_trace_s cannot be long, whatever the speed."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", LongTraceWarning)
        res = gf.trace(plane_scene(4), photons=10**9, time_limit=0.3, long_trace_s=1.0)
    assert res.stop_reason in ("time_limit", "photons")


def test_a_fresh_program_s_machine_code_compile_is_not_taken_for_slow_tracing(gl, monkeypatch):
    """llvmpipe compiles a program to machine code at its first dispatch (a full-spectrum shader:
    seconds, unless Mesa's shader disk cache has it): that time was counted as the first batch's
    tracing, so a 40,000-photon trace was projected at "6.76 min ... 98.6 photons/s" and warned.
    The trace now waits for it in an empty dispatch, counted as compile time. A comment with a
    fresh nonce makes the source new to any cache."""
    from greenflux.gpu import programs
    nonce = os.urandom(8).hex()
    assemble = programs.assemble

    def fresh(entry, defines=None, **kw):
        source = assemble(entry, defines, **kw)
        source.text += f"// {nonce}\n"
        return source

    monkeypatch.setattr(programs, "assemble", fresh)
    with warnings.catch_warnings():
        warnings.simplefilter("error", LongTraceWarning)
        res = gf.trace(plane_scene(4, spectral_leaf=True), photons=20_000, batches=8, spectral="full",
                       wavelengths=(400, 700, 30), long_trace_s=60.0)
    t = res.timings
    assert res.stop_reason == "photons" and t["trace_s"] < t["compile_s"], t


def test_10_12_photons_warn_within_the_first_batch(gl):
    """photons=10**12 without a time limit used to start days of tracing without a word. The speed
    of the first dispatches (after 0.5 s of them, or the first batch, whichever comes first)
    projects the run: the warning comes before a second batch. Raised here as an error, it stops
    the trace."""
    settings = TraceSettings.make(photons=10**12)
    with TraceJob(plane_scene(4), settings, long_trace_s=1.0) as job:
        with warnings.catch_warnings():
            warnings.simplefilter("error", LongTraceWarning)
            with pytest.raises(LongTraceWarning, match=r"1,000,000,000,000 photons"):
                job.run_batch()
                job.run_batch()
        assert job.batches_done <= 1 and job.photons_per_s > 0
        assert job.estimate().seconds > 1.0


def test_projected_seconds():
    """A target run's time is unknown until its error is (nan): then the sooner of the cap, the
    time limit and the time to the target."""
    assert estimate.LEDGER_ROWS == len(LEDGER_TERMS)
    fixed = TraceSettings.make(photons=10**6)
    assert estimate.projected_seconds(fixed, 1e4) == 100.0
    limited = TraceSettings.make(photons=10**6, time_limit=30.0)
    assert estimate.projected_seconds(limited, 1e4) == 30.0
    target = TraceSettings.make(photons=10**6, target_error=0.01)
    assert np.isnan(estimate.projected_seconds(target, 1e4))
    assert estimate.projected_seconds(target, 1e4, elapsed_s=2.0, to_target_s=5.0) == 7.0
    both = TraceSettings.make(photons=10**6, target_error=0.01, time_limit=30.0)
    assert estimate.projected_seconds(both, 1e4) == 30.0
