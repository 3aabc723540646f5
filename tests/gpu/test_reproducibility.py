"""Determinism, independence of seeds, and honest error bars."""

import numpy as np
import pytest
from scipy import stats

import greenflux as gf
from greenflux.core.geometry.triangles import triangle_solid_angle_sr
from greenflux.scenes.paper import complex_scene
from greenflux.scenes.primitives import grid_plane


def small_complex(per_face=True):
    return complex_scene(cubes=60, seed=5, per_face=per_face)


def test_same_seed_is_bit_identical(gl):
    scene = small_complex()
    a = gf.trace(scene, photons=30_000, seed=7, wavelengths=(400, 700, 10))
    b = gf.trace(scene, photons=30_000, seed=7, wavelengths=(400, 700, 10), dispatch_photons=1000)
    for name in ("ground", "cube0003"):
        assert np.array_equal(a.absorbed(name, per_face=True), b.absorbed(name, per_face=True))
        assert np.array_equal(a.stderr(name, per_face=True), b.stderr(name, per_face=True))
    assert a.ledger == b.ledger and a.segments == b.segments


def test_different_seeds_differ(gl):
    scene = small_complex()
    a = gf.trace(scene, photons=30_000, seed=7)
    b = gf.trace(scene, photons=30_000, seed=8)
    assert not np.array_equal(a.absorbed("ground", per_face=True), b.absorbed("ground", per_face=True))
    # ... but agree within their errors.
    diff = a.total("ground") - b.total("ground")
    assert abs(diff) < 4 * np.hypot(a.total_stderr("ground"), b.total_stderr("ground"))


def test_error_bars_are_calibrated(gl):
    """Over 24 seeds × 16 faces with analytic truth, the share within 2σ matches the t distribution
    of a 16-batch estimate (0.936) within its binomial 0.1 %-99.9 % range."""
    scene = gf.Scene()
    v, f = grid_plane(4.0, 4.0, 2, 4)
    scene.add_mesh("plane", v, f, gf.Material("black", reflectance=0.0), per_face=True)
    lamp = scene.add_lamp(gf.PointLamp((0.4, 0.1, 1.5), power=100.0))
    truth = 100.0 / (4 * np.pi) * triangle_solid_angle_sr(v[f], lamp.position)
    inside, total = 0, 0
    for seed in range(24):
        res = gf.trace(scene, photons=20_000, seed=1000 + seed, batches=16)
        z = (res.total("plane", per_face=True) - truth) / res.total_stderr("plane", per_face=True)
        inside += int(np.sum(np.abs(z) < 2.0))
        total += len(z)
    p = 1.0 - 2.0 * stats.t.sf(2.0, df=15)
    lo, hi = stats.binom.ppf(0.001, total, p), stats.binom.ppf(0.999, total, p)
    assert lo <= inside <= hi, (inside, total, lo, hi)


def test_trace_job_runs_batch_by_batch_and_gives_marked_partial_results(gl):
    scene = small_complex(per_face=False)
    settings = gf.TraceSettings.make(photons=32_000, seed=4, batches=16)
    with gf.TraceJob(scene, settings) as job:
        for _ in range(4):
            job.run_batch()
        assert job.progress == 0.25 and not job.done
        assert 0 < job.relative_error() < 1
        partial = job.result(partial=True)
        with pytest.raises(RuntimeError, match="not finished"):
            job.result()
        while not job.done:
            job.run_batch()
        final = job.result()
    assert partial.partial and not final.partial and partial.photons == 8_000
    assert "PARTIAL" in repr(partial)
    # The partial estimate is scaled to the whole lamp power and agrees with the final one.
    assert partial.ledger["emitted"] == final.ledger["emitted"]
    diff = partial.ledger["absorbed"] - final.ledger["absorbed"]
    assert abs(diff) < 4 * partial.ledger_stderr["absorbed"]
    # Batch-by-batch equals all at once, bit for bit.
    once = gf.trace(scene, photons=32_000, seed=4, batches=16)
    assert once.ledger == final.ledger


def test_stratified_emission_lowers_the_error_of_direct_light_without_bias(gl):
    """Sobol'-stratified emission (the default) against plain Monte Carlo on a black plane under a
    point lamp: both agree with the analytic truth within their errors, and the stratified per-face
    errors are well below the plain ones (measured ≈ 0.5×, i.e. 4× less variance)."""
    scene = gf.Scene()
    v, f = grid_plane(8.0, 8.0, 8, 8)
    scene.add_mesh("plane", v, f, gf.Material("black", reflectance=0.0), per_face=True)
    lamp = scene.add_lamp(gf.PointLamp((0.3, -0.2, 2.0), power=500.0))
    truth = 500.0 / (4 * np.pi) * triangle_solid_angle_sr(v[f], lamp.position)
    errors = {}
    for stratified in (False, True):
        res = gf.trace(scene, photons=200_000, seed=31, batches=32, stratified=stratified)
        got, err = res.total("plane", per_face=True), res.total_stderr("plane", per_face=True)
        z = (got - truth) / err
        assert np.abs(z).max() < stats.norm.isf(0.001 / (2 * len(z)))
        assert stats.chi2.ppf(0.001, len(z)) < float(np.sum(z * z)) < stats.chi2.ppf(0.999, len(z))
        errors[stratified] = err
    assert np.median(errors[True] / errors[False]) < 0.7


def test_batches_of_several_large_dispatches_count_every_photon(gl):
    """A batch traced in dispatches at the GL workgroup-count limit (65 535 groups of 64) keeps
    all of them: a dispatch beyond that limit once failed silently, and the batch then counted
    only its last dispatch's photons (found by the GPU benchmark's black-sphere check)."""
    from greenflux.core.settings import MAX_DISPATCH_PHOTONS
    from greenflux.scenes.primitives import icosphere
    v, f = icosphere(1.0, 2, inward=True)
    scene = gf.Scene()
    scene.add_mesh("sphere", v, f, gf.Material("black", reflectance=0.0))
    scene.add_lamp(gf.PointLamp((0.1, 0.0, 0.2), power=100.0))
    photons = 2 * MAX_DISPATCH_PHOTONS + 1000  # two batches of just over one full dispatch
    res = gf.trace(scene, photons=photons, seed=1, batches=2, dispatch_photons=MAX_DISPATCH_PHOTONS)
    assert res.ledger["escaped"] == 0.0
    assert res.ledger["absorbed"] == pytest.approx(100.0, rel=1e-12)
    assert res.ledger["emitted"] == pytest.approx(100.0, rel=1e-12)
    with pytest.raises(gf.InputError, match="dispatch_photons"):
        gf.trace(scene, photons=1000, dispatch_photons=MAX_DISPATCH_PHOTONS + 64)


def test_a_split_trace_is_one_job_for_the_operator_and_for_gf_trace(gl):
    """The job the Blender operator and the command line drive batch by batch for a split trace
    (gpu/tracer.py make_job) gives gf.trace's result bit for bit; a partial result waits until
    every light component has two batches, and only the part now tracing holds GPU buffers."""
    from greenflux.gpu.tracer import ComponentJob, make_job
    scene = small_complex(per_face=False)
    scene.add_lamp(gf.PointLamp((1.0, 1.0, 6.0), power=300.0, name="second"))
    groups = {"first": [scene.lamps[0].name], "second": ["second"]}
    settings = gf.TraceSettings.make(photons=16_000, seed=9, batches=4, wavelengths=(400, 700, 30))
    with make_job(scene, settings, groups) as job:
        assert isinstance(job, ComponentJob) and list(job.parts) == ["first", "second"]
        progress = []
        while not job.done:
            if job.batches_done < 2:
                with pytest.raises(RuntimeError, match="two batches"):
                    job.result(partial=True)
            job.run_batch()
            progress.append(job.progress)
            assert sum(not j.tracer.released for j in job._running()) <= 1
        split = job.result()
    assert progress == sorted(progress) and progress[-1] == pytest.approx(1.0)
    assert job.photons_done == split.photons == sum(p.settings.photons for p in job.parts.values())
    once = gf.trace(scene, settings=settings, components=groups)
    assert once.ledger == split.ledger and list(once.components) == list(split.components)
    for name in groups:
        assert np.array_equal(once.components[name].absorbed("ground"), split.components[name].absorbed("ground"))
        assert once.components[name].settings == job.parts[name].settings
