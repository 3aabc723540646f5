"""Spectra, the spectral grid and photon units (core/spectra/spectrum.py, core/spectra/units.py)."""

import time

import numpy as np
from scipy.integrate import trapezoid
import pytest

from greenflux.core.errors import InputError
from greenflux.core.spectra.spectrum import SpectralGrid, Spectrum, colour_science
from greenflux.core.spectra.units import (AVOGADRO_PER_MOL, LIGHT_SPEED_M_S, PLANCK_J_S,
                                  photon_energy_j, spectrum_watts_per_umol_s, umol_per_joule)

# colour through core.spectra.spectrum, which imports it (on first use) with its matplotlib warning silenced
colour = colour_science()


def random_spectrum(rng, lo, hi, n, name="random"):
    w = np.unique(np.concatenate([[lo, hi], rng.uniform(lo, hi, n - 2)]))
    return Spectrum(w, rng.uniform(0.0, 2.0, w.size), name=name)


# --- Spectrum -------------------------------------------------------------------------------

def test_spectrum_interpolates_and_is_zero_outside():
    s = Spectrum([400, 410, 450], [1, 2, 4], name="s")
    np.testing.assert_array_equal(s([390, 400, 405, 430, 450, 460]), [0, 1, 1.5, 3, 4, 0])
    assert s(405.0).shape == ()
    assert s.integral() == pytest.approx(10 * 1.5 + 40 * 3.0, rel=1e-15)


def test_spectrum_arrays_are_read_only_copies():
    w = np.array([400.0, 500.0])
    s = Spectrum(w, [1.0, 2.0])
    w[0] = 1.0
    assert s.wavelengths_nm[0] == 400.0 and s.wavelengths_nm.dtype == np.float64
    with pytest.raises(ValueError):
        s.values[0] = 5.0


@pytest.mark.parametrize("w, v, match", [
    ([400, 500, 450], [1, 1, 1], r"'bad'.*index 2 is 450 nm after 500 nm"),
    ([400, 400], [1, 1], r"'bad'.*strictly increasing.*index 1"),
    ([400, 500], [1, np.nan], r"'bad'.*index 1 \(500 nm\)"),
    ([400, np.inf], [1, 1], r"'bad'.*index 1"),
    ([-5, 500], [1, 1], r"'bad'.*index 0.*> 0 nm"),
    ([400], [1], r"'bad'.*at least 2 samples"),
    ([400, 500, 600], [1, 2], r"'bad'.*3 wavelengths but 2 values"),
    ([[400, 500]], [[1, 2]], r"'bad'.*1-D"),
    (["a", "b"], [1, 2], r"'bad'.*must be numbers"),
])
def test_spectrum_validation_names_spectrum_and_index(w, v, match):
    with pytest.raises(InputError, match=match):
        Spectrum(w, v, name="bad")


def test_colour_round_trip_d65():
    sd = colour.SDS_ILLUMINANTS["D65"]
    s = Spectrum.from_sd(sd)
    assert s.name == "D65"
    np.testing.assert_array_equal(s.wavelengths_nm, sd.wavelengths)
    np.testing.assert_array_equal(s.values, sd.values)
    back = s.to_sd()
    assert isinstance(back, colour.SpectralDistribution)
    np.testing.assert_array_equal(back.wavelengths, sd.wavelengths)
    np.testing.assert_array_equal(back.values, sd.values)
    x = np.array([250.0, 300.0, 302.5, 555.5, 780.0, 800.0])
    np.testing.assert_allclose(back[x], s(x), rtol=1e-15)
    assert back[250.0] == 0.0 and back[800.0] == 0.0
    assert Spectrum.from_sd(sd, name="daylight").name == "daylight"
    with pytest.raises(InputError, match="SpectralDistribution"):
        Spectrum.from_sd({300: 1.0})


# --- SpectralGrid ---------------------------------------------------------------------------

def test_grid_defaults_and_geometry():
    g = SpectralGrid()
    assert (g.start_nm, g.end_nm, g.width_nm, g.n_buckets) == (300.0, 800.0, 5.0, 100)
    assert g.edges_nm.shape == (101,) and g.edges_nm[-1] == 800.0
    np.testing.assert_allclose(g.centres_nm[:2], [302.5, 307.5])
    with pytest.raises(ValueError):
        g.edges_nm[0] = 0.0
    # Within 1e-9 relative of a whole number of buckets is accepted; the user's end is kept.
    g2 = SpectralGrid(300, 800 + 1e-8, 5)
    assert g2.n_buckets == 100 and g2.edges_nm[-1] == 800 + 1e-8


def test_grid_equality_hash_coerce_repr():
    g = SpectralGrid(400, 700, 10)
    assert g == SpectralGrid.coerce((400, 700, 10)) == SpectralGrid(400.0, 700.0, 10.0)
    assert g != SpectralGrid(400, 700, 5)
    assert {g: 1}[SpectralGrid(400, 700, 10)] == 1
    assert SpectralGrid.coerce(g) is g
    assert repr(g) == "SpectralGrid(start_nm=400, end_nm=700, width_nm=10)"
    with pytest.raises(InputError, match="SpectralGrid or a"):
        SpectralGrid.coerce((400, 700))


@pytest.mark.parametrize("args, match", [
    ((300, 800, 0.5), r"width_nm must be within 1\.\.100 nm, got 0\.5"),
    ((300, 800, 101), r"width_nm must be within 1\.\.100 nm, got 101"),
    ((300, 800, 7), r"\(end_nm - start_nm\) / width_nm = \(800 - 300\) / 7"),
    ((300, 300, 5), r"end_nm \(300\) must be greater than start_nm"),
    ((0, 800, 5), r"start_nm must be > 0"),
    ((300, np.nan, 5), r"end_nm must be a finite number"),
    (("300", 800, 5), r"start_nm must be a finite number"),
    ((300, 800, True), r"width_nm must be a finite number"),
])
def test_grid_validation(args, match):
    with pytest.raises(InputError, match=match):
        SpectralGrid(*args)


def test_bucket_means_hand_computed_with_jump_to_zero():
    # Ramp 0 -> 4 over 302-304 nm, zero outside: the jump at 304 nm must not be smeared.
    s = Spectrum([302, 304], [0, 4])
    g = SpectralGrid(300, 310, 5)
    np.testing.assert_allclose(g.bucket_integrals(s), [4.0, 0.0], rtol=0, atol=1e-15)
    np.testing.assert_allclose(g.bucket_means(s), [0.8, 0.0], rtol=0, atol=1e-15)


def test_bucket_means_exact_against_fine_trapezoid():
    rng = np.random.default_rng(1)
    s = random_spectrum(rng, 290, 810, 60)  # covers the grid: no jump inside it
    g = SpectralGrid(300, 800, 5)
    n_sub = 1000  # 1e5 sub-intervals in all, h = 0.005 nm
    h = g.width_nm / n_sub
    x = g.edges_nm[:-1, None] + h * np.arange(n_sub + 1)
    reference = trapezoid(s(x), x, axis=1)
    # Trapezoid error on a piecewise-linear function comes only from the sub-intervals holding a
    # kink: at most h^2 |slope change| / 8 for each kink (edges are nodes of x).
    w, v = s.wavelengths_nm, s.values
    kinks = np.abs(np.diff(np.diff(v) / np.diff(w)))
    inside = (w[1:-1] > g.start_nm) & (w[1:-1] < g.end_nm)
    bucket = np.searchsorted(g.edges_nm, w[1:-1][inside]) - 1
    bound = np.bincount(bucket, h * h / 8 * kinks[inside], minlength=g.n_buckets)
    error = np.abs(g.bucket_integrals(s) - reference)
    assert np.all(error <= bound + 1e-12)
    np.testing.assert_allclose(g.bucket_means(s), g.bucket_integrals(s) / g.width_nm, rtol=1e-15)


@pytest.mark.parametrize("grid", [(250, 850, 3), (290, 810, 1), (200, 900, 100)])
def test_energy_conservation_full_coverage(grid):
    s = random_spectrum(np.random.default_rng(2), 300, 790, 500)
    assert SpectralGrid.coerce(grid).bucket_integrals(s).sum() == pytest.approx(s.integral(),
                                                                               rel=1e-12)


def test_energy_conservation_d65():
    s = Spectrum.from_sd(colour.SDS_ILLUMINANTS["D65"])
    g = SpectralGrid(300, 780, 5)
    assert g.bucket_integrals(s, outside="error").sum() == pytest.approx(s.integral(), rel=1e-13)
    np.testing.assert_allclose(g.bucket_means(s), 0.5 * (s.values[:-1] + s.values[1:]), rtol=1e-13)


def test_partial_coverage_gives_the_covered_part_exactly():
    s = random_spectrum(np.random.default_rng(3), 300, 790, 300)
    g = SpectralGrid(401, 603, 2)
    w = s.wavelengths_nm
    cut = np.concatenate([[401.0], w[(w > 401) & (w < 603)], [603.0]])
    assert g.bucket_integrals(s).sum() == pytest.approx(trapezoid(s(cut), cut), rel=1e-12)


def test_outside_rules():
    s = Spectrum([402.5, 700], [1.0, 1.0], name="narrow")
    g = SpectralGrid(300, 800, 5)
    m = g.bucket_means(s)
    assert np.all(m[g.centres_nm < 400] == 0) and np.all(m[g.centres_nm > 700] == 0)
    assert m[20] == pytest.approx(0.5) and np.all(m[21:80] == pytest.approx(1.0))
    with pytest.raises(InputError, match=r"'narrow'.*402\.5-700 nm.*uncovered 300-402\.5 nm, "
                                         r"700-800 nm"):
        g.bucket_means(s, outside="error")
    g.bucket_means(s, outside="zero")
    SpectralGrid(410, 700, 10).bucket_means(s, outside="error")  # covered: fine
    with pytest.raises(InputError, match="outside must be 'zero' or 'error'"):
        g.bucket_means(s, outside="clamp")


def test_constants_and_bad_inputs():
    g = SpectralGrid(400, 700, 10)
    np.testing.assert_array_equal(g.bucket_means(0.3), np.full(30, 0.3))
    np.testing.assert_allclose(g.bucket_integrals(2), np.full(30, 20.0))
    with pytest.raises(InputError, match="finite"):
        g.bucket_means(np.nan)
    with pytest.raises(InputError, match="Spectrum or a number"):
        g.bucket_means([1.0, 2.0])


def test_bucket_means_is_fast():
    s = random_spectrum(np.random.default_rng(4), 280, 820, 2000)
    g = SpectralGrid(300, 800, 1)
    best = np.inf
    for _ in range(5):
        t0 = time.perf_counter()
        g.bucket_means(s)
        best = min(best, time.perf_counter() - t0)
    assert best < 0.02  # about 0.1 ms when measured; generous for slow CI machines


# --- units ----------------------------------------------------------------------------------

def test_constants_are_exact_2019_si():
    assert PLANCK_J_S == 6.62607015e-34
    assert LIGHT_SPEED_M_S == 299792458.0
    assert AVOGADRO_PER_MOL == 6.02214076e23
    # written out in core.spectra.units (SciPy is not imported there): the same as scipy.constants
    from scipy import constants
    assert (PLANCK_J_S, LIGHT_SPEED_M_S, AVOGADRO_PER_MOL) == (constants.h, constants.c, constants.N_A)


def test_photon_conversions_hand_computed():
    hc = 6.62607015e-34 * 299792458.0
    assert photon_energy_j(550) == pytest.approx(hc / 550e-9, rel=1e-15)
    assert umol_per_joule(550) == pytest.approx(550e-9 / (hc * 6.02214076e23) * 1e6, rel=1e-15)
    watts = 6.02214076e23 * 1e-6 * hc / 550e-9  # 1 umol/s at 550 nm
    assert 1.0 / umol_per_joule(550) == pytest.approx(watts, rel=1e-14)
    assert watts == pytest.approx(0.2175, abs=1e-4)
    np.testing.assert_allclose(umol_per_joule([400, 700]), [3.3437, 5.8515], rtol=1e-4)
    with pytest.raises(InputError, match="wavelength_nm"):
        photon_energy_j([500, 0])


def test_watts_per_umol_s_analytic_spectra():
    flat = Spectrum([400, 700], [3.0, 3.0])  # mean photon wavelength 550 nm
    assert spectrum_watts_per_umol_s(flat) == pytest.approx(1 / umol_per_joule(550), rel=1e-14)
    ramp = Spectrum([400, 700], [0.0, 300.0])  # S = lambda - 400: mean wavelength 600 nm
    assert spectrum_watts_per_umol_s(ramp) == pytest.approx(1 / umol_per_joule(600), rel=1e-14)


def test_watts_per_umol_s_against_simpson():
    s = random_spectrum(np.random.default_rng(5), 380, 780, 400)
    w = s.wavelengths_nm
    mid = 0.5 * (w[:-1] + w[1:])
    f = lambda x: s(x) * umol_per_joule(x)  # noqa: E731  quadratic per segment: Simpson exact
    photons = np.sum(np.diff(w) / 6 * (f(w[:-1]) + 4 * f(mid) + f(w[1:])))
    assert spectrum_watts_per_umol_s(s) == pytest.approx(s.integral() / photons, rel=1e-12)


def test_watts_per_umol_s_rejects_unphysical_spectra():
    with pytest.raises(InputError, match=r"'dark' carries no power"):
        spectrum_watts_per_umol_s(Spectrum([400, 700], [0, 0], name="dark"))
    with pytest.raises(InputError, match=r"'neg'.*negative power -1 at 700 nm"):
        spectrum_watts_per_umol_s(Spectrum([400, 700], [2, -1], name="neg"))
