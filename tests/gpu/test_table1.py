"""The GPUFlux paper's shader test and Table 1 (benchmarks/table1.py): a soybean PROSPECT-D leaf in
a black enclosure absorbs 1 - R - T, reflects R and transmits T of the light reaching it, per 5 nm
bucket within the reported errors, and the integrated ratios simulated / input are 1 within 3σ."""

import numpy as np
import pytest

import greenflux as gf
from greenflux.benchmarks import table1
from greenflux.apps.cli import main
from greenflux.core.geometry.sensor import sensor_grid
from greenflux.scenes.paper import shader_test_scene

# ~1 s each on llvmpipe (2 cores). "sampled" needs more photons: its rarest event (transmission at
# 430 nm, T ≈ 5e-4 of A ≈ 0.96) must happen ~100 times per bucket for a Gaussian z.
FULL_PHOTONS = 200_000
SAMPLED_PHOTONS = 10**6
CASES = table1.lamp_cases()


@pytest.fixture(scope="module")
def runs(gl_context):
    """One trace per (lamp case, strategy), shared by the tests below."""
    with gl_context:
        return {(case, strategy): table1.measure(photons=photons, spectrum=CASES[case][1], seed=7, spectral=strategy)
                for case, strategy, photons in (("a", "full", FULL_PHOTONS), ("b", "full", FULL_PHOTONS),
                                                ("a", "sampled", SAMPLED_PHOTONS))}


RUNS = [("a", "full"), ("b", "full"), ("a", "sampled")]


@pytest.mark.parametrize("key", RUNS)
def test_fractions_per_bucket_equal_the_leaf_input(gl, runs, key):
    test = runs[key]
    assert test.result.spectral_strategy == key[1]
    n = len(test.reaching_w)
    bound = table1.bonferroni_z(len(table1.QUANTITIES) * n, test.result.settings.batches)
    for q in table1.QUANTITIES:
        z = test.z(q)
        assert z.shape == (n,) and np.all(np.isfinite(z))
        assert np.abs(z).max() < bound, (q, np.round(z, 2))
    # The input really is the leaf's own optics: 1 - R - T, with R, T of the side facing the spot.
    optics = table1.soybean_leaf().bucket_optics(test.result.grid)
    np.testing.assert_array_equal(test.input_fraction["reflected"], optics[:, 2])
    np.testing.assert_array_equal(test.input_fraction["transmitted"], optics[:, 3])
    np.testing.assert_array_equal(test.input_fraction["absorbed"], 1.0 - optics[:, 2] - optics[:, 3])


@pytest.mark.parametrize("key", RUNS)
def test_ledger_closes_per_bucket(gl, runs, key):
    res = runs[key].result
    assert res.ledger_residual() < 1e-12
    for term in ("escaped", "cut_depth", "cut_power", "lost_roulette"):
        assert res.ledger[term] == 0.0, term
    # What left the lamp is what the leaf absorbed, reflected and transmitted, bucket by bucket,
    # up to the reweighting's own ledger term ("full"; zero in "sampled").
    spectral = res.ledger_spectral
    parts = sum(res.absorbed(name) for name in ("shader", "lower", "upper")) + spectral["lost_reweight"]
    np.testing.assert_allclose(parts, spectral["emitted"], rtol=1e-12, atol=0.0)
    assert res.ledger["emitted"] == pytest.approx(table1.POWER_W, rel=1e-8)


@pytest.mark.parametrize("key", RUNS)
def test_integrated_ratios_are_one_within_3_sigma(gl, runs, key):
    test = runs[key]
    for q in table1.QUANTITIES:
        sigma = np.hypot(test.ratio_stderr(q), table1.OPTICS_REL_TOL)
        assert abs(test.ratio(q) - 1.0) < 3.0 * sigma, (q, test.ratio(q), test.ratio_stderr(q))
    m_in, m_sim, m_err = test.mccree_absorbed()
    assert abs(m_sim - m_in) < 3.0 * (m_err + table1.OPTICS_REL_TOL * m_in)
    if key[1] == "full":  # better than the paper's 0.98-0.99 at a fifth of its 1 M rays
        for q in table1.QUANTITIES:
            assert abs(test.ratio(q) - 1.0) < 0.01


def test_every_photon_meets_the_leaf_first(gl):
    """With a black leaf the halves absorb exactly nothing: no light reaches them but through the
    leaf, so their tallies are exactly the reflected and transmitted light."""
    res = gf.trace(shader_test_scene(gf.Material("black", reflectance=0.0)), photons=50_000, seed=3,
                   wavelengths=table1.WAVELENGTHS, spectral="full")
    assert res.total("lower") == 0.0 and res.total("upper") == 0.0
    np.testing.assert_array_equal(res.absorbed("shader"), res.ledger_spectral["emitted"])


def test_input_is_the_side_the_spot_lights(gl):
    """The spot shines up at the leaf's back (grid_plane faces +z): a leaf with other optics on
    each side must be measured against its back's."""
    leaf = gf.Material("two-faced", reflectance=0.4, transmittance=0.1, reflectance_back=0.1, transmittance_back=0.3)
    test = table1.measure(photons=50_000, seed=2, leaf=leaf)
    np.testing.assert_array_equal(test.input_fraction["reflected"], 0.1)
    np.testing.assert_array_equal(test.input_fraction["transmitted"], 0.3)
    for q in table1.QUANTITIES:
        assert abs(test.ratio(q) - 1.0) < 3.0 * np.hypot(test.ratio_stderr(q), table1.OPTICS_REL_TOL), q


def _plane_sensor(height_m, facing_up):
    """One triangle far wider than the enclosure (no shared edges; walls bound what crosses it)."""
    v = np.array([[-2.0, -2.0, height_m], [4.0, -2.0, height_m], [-2.0, 4.0, height_m]])
    return v, np.array([[0, 1, 2]] if facing_up else [[0, 2, 1]])


def _sensed(decoy):
    scene = shader_test_scene(table1.soybean_leaf())
    scene.add_sensor("downward", *_plane_sensor(-1e-4, facing_up=True))  # counts only light going down
    scene.add_sensor("upward", *_plane_sensor(1e-4, facing_up=False))    # counts only light going up
    if decoy:  # outside the closed enclosure: never crossed, but gives the sensor BVH an inner root
        scene.add_sensor("decoy", *sensor_grid(0.1, 0.1, 3, 3, height_m=-0.5, centre=(1.5, 0.0)))
    return gf.trace(scene, photons=FULL_PHOTONS, seed=5, wavelengths=table1.WAVELENGTHS, spectral="full")


def test_sensors_below_and_above_the_leaf_read_the_halves_exactly(gl):
    """The light going down through a plane 0.1 mm below the leaf is, bit for bit, what the lower
    half absorbs (the upward spot beam does not count on a one-sided sensor facing up); the same
    above. Only a photon reaching a wall within 0.1 mm of the leaf could tell them apart:
    probability ~(0.1 mm / 0.42 m)² ≈ 6e-8 per photon."""
    res = _sensed(decoy=True)
    np.testing.assert_array_equal(res.incident_w("downward", per_face=False), res.absorbed("lower"))
    np.testing.assert_array_equal(res.incident_w("upward", per_face=False), res.absorbed("upper"))


def test_sensors_alone_read_the_halves_exactly(gl):
    """One-triangle sensors: their BVH is a single leaf (the case that once counted twice)."""
    res = _sensed(decoy=False)
    np.testing.assert_array_equal(res.incident_w("downward", per_face=False), res.absorbed("lower"))
    np.testing.assert_array_equal(res.incident_w("upward", per_face=False), res.absorbed("upper"))


def test_cli_prints_table1(gl, capsys):
    assert main(["table1", "--photons", "20000"]) == 0
    out = capsys.readouterr().out
    for word in ("absorbed", "reflected", "transmitted", "McCree-weighted absorbed", "paper ratio",
                 "case a: constant spectrum", "case b: sunlight", "device:"):
        assert word in out, word
    assert "0.981" in out and "0.992" in out and "0.995" in out  # the paper's case a ratios
