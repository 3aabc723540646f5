"""Photons suspended and resumed across passes (gpu/photon_resume.py): on a device with a loop
limit (llvmpipe before Mesa 25) that is how paths of any length are traced. Forced here with a
budget of 3 segments on whatever device the tests run on, so that nearly every photon is
suspended several times: the answers must be those of an unsuspended trace to the bit, with
sensors, instances, full and one-channel spectra, roulette and persistent lanes."""

import numpy as np
import pytest

import greenflux as gf
from greenflux.core.settings import TraceSettings
from greenflux.gpu import photon_resume
from greenflux.gpu.trace_job import TraceJob
from test_read_and_lane_paths import _answers, _scene


def _traced(scene, **settings):
    with TraceJob(scene, TraceSettings.make(**settings)) as job:
        while not job.done:
            job.run_batch()
        return job.result(), job.tracer.resume_passes


@pytest.mark.parametrize("spectral,roulette", [("sampled", 0.0), ("full", 0.0), ("auto", 0.05)])
def test_suspended_photons_give_the_unsuspended_answers_to_the_bit(gl, monkeypatch, spectral, roulette):
    settings = dict(photons=20_000, seed=7, spectral=spectral, wavelengths=(400, 700, 20), roulette=roulette)
    monkeypatch.setenv(photon_resume.RESUME_SEGMENTS_ENV, "0")
    plain, none = _traced(_scene(), **settings)
    monkeypatch.setenv(photon_resume.RESUME_SEGMENTS_ENV, "3")
    resumed, passes = _traced(_scene(), **settings)
    assert none == 0 and passes > 0 and resumed.features["RESUME_SEGMENTS"] == 3
    assert resumed.segments == plain.segments
    for a, b in zip(_answers(plain), _answers(resumed)):
        np.testing.assert_array_equal(a, b)
    assert resumed.ledger_residual() < 1e-12


def test_a_dispatch_never_holds_more_photons_than_a_record_area(gl, monkeypatch):
    """Every photon of a pass may be suspended: the dispatches are capped at the area's capacity
    (here a 100-bucket full spectrum: 8 MiB / 864 bytes), whatever dispatch_photons asks; a small
    trace gets areas as large as its largest dispatch only."""
    monkeypatch.setenv(photon_resume.RESUME_SEGMENTS_ENV, "2")
    settings = TraceSettings.make(photons=200_000, spectral="full", wavelengths=(300, 800, 5), dispatch_photons=1 << 20)
    with TraceJob(_scene(), settings) as job:
        capacity = job.plan.resume_capacity
        assert capacity == photon_resume.AREA_BYTES // (4 * (photon_resume.STATE_WORDS + 2 * 100)) // 64 * 64
        assert job.pacer.limit == capacity < 200_000 // 16  # below the batches' 12 500 photons
        assert job.memory["resume"] == 4 * (photon_resume.HEADER_WORDS + 2 * capacity * job.plan.resume_record_words)
        while not job.done:
            job.run_batch()
        assert job.pacer.longest_s > 0.0 and job.result().ledger_residual() < 1e-12
    with TraceJob(_scene(), TraceSettings.make(photons=2_000, batches=4)) as small:
        assert small.plan.resume_capacity == 512  # 500-photon batches, rounded up to the workgroup


def test_the_budget_follows_the_device_and_the_shader():
    limited = "llvmpipe (LLVM 15.0.6, 256 bits) | 4.5 (Core Profile) Mesa 22.3.6 | Mesa/X.org"
    unlimited = "llvmpipe (LLVM 15.0.6, 256 bits) | 4.5 (Core Profile) Mesa 25.0.7 | Mesa"
    gpu = "NVIDIA H100 80GB HBM3/PCIe/SSE2 | 4.6.0 NVIDIA 550.54.15 | NVIDIA Corporation"
    with pytest.MonkeyPatch.context() as mp:
        mp.delenv(photon_resume.RESUME_SEGMENTS_ENV, raising=False)
        assert photon_resume.segment_budget(unlimited, 100, True, True) == 0
        assert photon_resume.segment_budget(gpu, 100, True, True) == 0
        grey = photon_resume.segment_budget(limited, 1, False, False)
        full = photon_resume.segment_budget(limited, 100, True, True)
        assert grey > full > 0
        # half the loop limit, by the iterations the shader spends per segment
        assert grey * (photon_resume.ITERATIONS_PER_SEGMENT + photon_resume.ITERATIONS_PER_CHANNEL) <= 65_535 // 2
        mp.setenv(photon_resume.RESUME_SEGMENTS_ENV, "12")
        assert photon_resume.segment_budget(gpu, 100, True, True) == 12


@pytest.mark.parametrize("value", ["some", "-3", "1.5"])
def test_a_bad_budget_is_refused_by_name(gl, monkeypatch, value):
    monkeypatch.setenv(photon_resume.RESUME_SEGMENTS_ENV, value)
    with pytest.raises(ValueError, match="GREENFLUX_RESUME_SEGMENTS"):
        gf.trace(_scene(), photons=1000, seed=1)
