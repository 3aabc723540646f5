"""The paper's shader test (its Figure 12): a material with wavelength-dependent R and T divides a
black enclosure; per bucket, the material absorbs P(λ)(1 - R - T), the black half below absorbs
P(λ) R (reflected) and the half above P(λ) T (transmitted)."""

import numpy as np
import pytest
from scipy import stats

import greenflux as gf
from greenflux.scenes.paper import shader_test_scene

NM = np.linspace(300.0, 800.0, 26)
REFLECTANCE = gf.Spectrum(NM, 0.05 + 0.4 * np.exp(-((NM - 550.0) / 60.0) ** 2), name="R")
TRANSMITTANCE = gf.Spectrum(NM, np.linspace(0.02, 0.5, NM.size), name="T")
GRID = (300, 800, 10)


def lamp_spectrum():
    return gf.Spectrum(NM, 1.0 + 0.8 * np.sin(NM / 40.0), name="wavy lamp")


@pytest.mark.parametrize("strategy", ["full", "sampled"])
def test_absorbed_reflected_transmitted_per_bucket(gl, strategy):
    leaf = gf.Material("leaf", reflectance=REFLECTANCE, transmittance=TRANSMITTANCE)
    scene = shader_test_scene(leaf, power_w=1000.0, spectrum=lamp_spectrum())
    res = gf.trace(scene, photons=200_000, seed=21, wavelengths=GRID, spectral=strategy, batches=32)
    assert res.spectral_strategy == strategy
    grid = res.grid
    emitted = res.ledger_spectral["emitted"]
    # The lamp's bucket powers are exact in "full" mode; sampled buckets vary, so compare per photon emitted.
    r, t = grid.bucket_means(REFLECTANCE), grid.bucket_means(TRANSMITTANCE)
    expected = {"shader": emitted * (1 - r - t), "lower": emitted * r, "upper": emitted * t}
    for name, truth in expected.items():
        got, err = res.absorbed(name), res.stderr(name)
        # Deterministic figures have a zero batch error: allow float32 optics rounding (1e-6) there.
        z = (got - truth) / np.sqrt(err**2 + (1e-6 * truth) ** 2 + 1e-30)
        n = len(z)
        assert np.abs(z).max() < stats.norm.isf(0.001 / (2 * n)), (name, np.round(z, 2))
    assert res.ledger_residual() < 1e-12
    assert res.ledger["escaped"] == 0.0


def test_full_spectrum_emits_the_lamp_spectrum_exactly(gl):
    scene = shader_test_scene(gf.Material("grey", reflectance=0.3), spectrum=lamp_spectrum())
    res = gf.trace(scene, photons=20_000, seed=2, wavelengths=GRID, spectral="full")
    spd = lamp_spectrum()
    shape = res.grid.bucket_integrals(spd) / spd.integral()
    # Each photon's start spectrum is rounded once to 2^-32 of its power: half a unit per bucket.
    np.testing.assert_allclose(res.ledger_spectral["emitted"], 1000.0 * shape, rtol=1e-12, atol=0.5 * 1000.0 / 2**32)


def test_grey_scene_uses_exact_channels(gl):
    """All-grey scenes trace one channel per lamp spectrum and expand on the host: the absorbed
    spectrum has exactly the lamp's shape."""
    scene = shader_test_scene(gf.Material("grey", reflectance=0.3, transmittance=0.2), spectrum=lamp_spectrum())
    res = gf.trace(scene, photons=50_000, seed=2, wavelengths=GRID)
    assert res.spectral_strategy == "grey"
    shape = res.ledger_spectral["emitted"] / res.ledger["emitted"]
    for name in ("shader", "lower", "upper"):
        np.testing.assert_allclose(res.absorbed(name), res.total(name) * shape, rtol=1e-12)
    assert res.total("shader") == pytest.approx(500.0, rel=1e-6)
    assert res.total("lower") / 300.0 == pytest.approx(1.0, abs=4 * res.total_stderr("lower") / 300.0)
