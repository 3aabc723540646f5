"""Plant light figures: exactness against independent integration, vectorisation, buckets, and
published values (each with its source and the reason for its tolerance)."""

import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy import constants
from scipy.integrate import trapezoid

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    import colour

import greenflux as gf
from greenflux.core.plant import action_spectra, plant_figures as pf, plant_figures_buckets as pb
from greenflux.core.spectra.spectrum import SpectralGrid, Spectrum
from greenflux.core.spectra.spectrum_io import read_spectrum_csv

HCN = constants.h * constants.c * constants.N_A   # J m mol-1
REPO = Path(__file__).resolve().parents[2]

DATA = Path(__file__).resolve().parents[1] / "data"


def dense_photons(w, e, lo, hi, weight=None, step=0.01):
    """Independent reference: trapezoids every 0.01 nm over [lo, hi] of E * lambda/(hcN_A) * w,
    with the samples added as nodes so that the kinks of E do not cost accuracy."""
    x = np.linspace(lo, hi, int(round((hi - lo) / step)) + 1)
    x = np.union1d(x, w[(w > lo) & (w < hi)])
    f = np.interp(x, w, e, left=0.0, right=0.0) * x * 1e-9 / HCN * 1e6
    if weight is not None:
        f = f * weight(x)
    return trapezoid(f, x)


def random_spectrum(seed=1, n=40):
    rng = np.random.default_rng(seed)
    # covers 320-800 nm (E jumps to 0 outside: no band may end there); band edges fall between samples
    w = np.concatenate([[320.0], np.sort(rng.uniform(330.0, 790.0, n - 2)), [800.0]])
    return w, rng.uniform(0.0, 2.0, n)


def spd(sd):
    return np.asarray(sd.wavelengths, float), np.asarray(sd.values, float)


# ---- exactness ---------------------------------------------------------------------------------

def test_flat_spectrum_has_the_analytic_photon_flux():
    w, e = np.array([300.0, 800.0]), np.ones(2)       # 1 W m-2 nm-1
    analytic = (700.0**2 - 400.0**2) / 2 * 1e-9 / HCN * 1e6
    assert pf.ppfd(w, e) == pytest.approx(analytic, rel=1e-13)
    assert pf.eppfd(w, e) == pytest.approx((750.0**2 - 400.0**2) / 2 * 1e-9 / HCN * 1e6, rel=1e-13)
    assert pf.par_w_m2(w, e) == pytest.approx(300.0, rel=1e-14)
    assert pf.ppfd_extended is pf.eppfd


def test_piecewise_linear_spectrum_matches_dense_trapezoids():
    w, e = random_spectrum()
    assert pf.ppfd(w, e) == pytest.approx(dense_photons(w, e, 400, 700), rel=1e-7)
    assert pf.eppfd(w, e) == pytest.approx(dense_photons(w, e, 400, 750), rel=1e-7)
    x = np.linspace(400, 700, 30001)
    assert pf.par_w_m2(w, e) == pytest.approx(trapezoid(np.interp(x, w, e), x), rel=1e-7)


def test_band_edges_are_interpolated_not_snapped():
    w = np.array([395.0, 405.0, 695.0, 705.0])
    e = np.array([0.0, 1.0, 1.0, 0.0])
    # E rises 0 -> 1 over 395-405 nm, so at 400 nm it is 0.5; energy inside = 0.5*5*(0.5+1) ...
    expected = 5 * (0.5 + 1.0) / 2 + 290.0 + 5 * (1.0 + 0.5) / 2
    assert pf.par_w_m2(w, e) == pytest.approx(expected, rel=1e-14)
    assert pf.ppfd(w, e) == pytest.approx(dense_photons(w, e, 400, 700), rel=1e-7)


def test_ypf_matches_dense_integration_with_the_pchip_rqe():
    w, e = random_spectrum(seed=2)
    # the RQE is zero outside 350-725 nm and jumps there, so the reference integrates 350-725 nm
    rqe = action_spectra.mccree_rqe()
    assert pf.ypf(w, e) == pytest.approx(dense_photons(w, e, 350, 725, rqe), rel=1e-7)
    chamber = action_spectra.mccree_rqe("chamber")
    assert pf.ypf(w, e, rqe=chamber) == pytest.approx(dense_photons(w, e, 350, 725, chamber), rel=1e-7)


def test_mccree_rqe_passes_through_the_table_and_is_zero_outside():
    table = action_spectra.read_table_csv(action_spectra.MCCREE_RQE_FILE, ("wavelength_nm", "field_mean"))
    rqe = action_spectra.mccree_rqe("field")
    np.testing.assert_allclose(rqe(table["wavelength_nm"]), table["field_mean"], rtol=1e-14)
    x = np.linspace(350, 725, 3751)
    assert 0.0 <= rqe(x).min() and rqe(x).max() == pytest.approx(1.0, abs=1e-12)  # PCHIP: no overshoot
    assert rqe(349.9) == 0.0 and rqe(725.1) == 0.0 and rqe(625.0) == 1.0
    with pytest.raises(gf.InputError, match="growth"):
        action_spectra.mccree_rqe("greenhouse")


# ---- shapes, errors ----------------------------------------------------------------------------

def test_figures_vectorise_over_cells():
    w, _ = random_spectrum(seed=3)
    cells = np.random.default_rng(4).uniform(0, 1, (3, 5, w.size))
    for figure in (pf.ppfd, pf.eppfd, pf.par_w_m2, pf.ypf, pf.red_far_red):
        got = figure(w, cells)
        assert got.shape == (3, 5)
        assert got[2, 4] == pytest.approx(figure(w, cells[2, 4]), rel=1e-13)


def test_bad_input_is_refused_with_a_reason():
    with pytest.raises(gf.InputError, match="ascending"):
        pf.ppfd([500.0, 400.0], [1.0, 1.0])
    with pytest.raises(gf.InputError, match="shape"):
        pf.ppfd([400.0, 500.0, 600.0], [1.0, 1.0])
    with pytest.raises(gf.InputError, match="finite"):
        pf.ppfd([400.0, 500.0], [1.0, np.nan])
    with pytest.raises(gf.InputError, match="definition"):
        pf.red_far_red([400.0, 800.0], [1.0, 1.0], "leafy")


def test_of_spectrum_applies_a_figure_to_a_spectrum():
    s = Spectrum([300.0, 800.0], [1.0, 1.0])
    assert pf.of_spectrum(pf.ppfd, s) == pf.ppfd(s.wavelengths_nm, s.values)
    assert pf.of_spectrum(pf.red_far_red, s, "broad") == pytest.approx(
        (700.0**2 - 600.0**2) / (800.0**2 - 700.0**2), rel=1e-13)
    with pytest.raises(gf.InputError, match="Spectrum"):
        pf.of_spectrum(pf.ppfd, [1, 2])


def test_red_far_red_of_a_flat_spectrum_and_of_a_dark_cell():
    w = np.array([300.0, 800.0])
    flat = pf.red_far_red(w, np.ones(2))
    assert flat == pytest.approx((665.0**2 - 655.0**2) / (735.0**2 - 725.0**2), rel=1e-13)
    ratios = pf.red_far_red(w, np.array([[1.0, 1.0], [0.0, 0.0]]))
    assert ratios[0] == pytest.approx(flat) and np.isnan(ratios[1])


# ---- buckets -----------------------------------------------------------------------------------

@pytest.mark.parametrize("name, sd", [("D65", colour.SDS_ILLUMINANTS["D65"]),
                                      ("HPS", colour.SDS_LIGHT_SOURCES["HPS"])])
def test_buckets_agree_with_the_per_nm_integral(name, sd):
    w, e = spd(sd)
    s = Spectrum(w, e)
    # tolerances: the flat-in-bucket error measured and bounded in plant_figures_buckets' note
    for width, tol_ppfd, tol_ypf in ((1.0, 2e-7, 1e-5), (5.0, 5e-6, 2e-4)):
        grid = SpectralGrid(300, 800, width)
        p = grid.bucket_integrals(s)
        assert pb.par_w_m2_from_buckets(grid, p) == pytest.approx(pf.par_w_m2(w, e), rel=1e-12)
        assert pb.ppfd_from_buckets(grid, p) == pytest.approx(pf.ppfd(w, e), rel=tol_ppfd)
        assert pb.eppfd_from_buckets(grid, p) == pytest.approx(pf.eppfd(w, e), rel=tol_ppfd)
        assert pb.ypf_from_buckets(grid.edges_nm, p) == pytest.approx(pf.ypf(w, e), rel=tol_ypf)
        assert pb.red_far_red_from_buckets(grid, p) == pytest.approx(pf.red_far_red(w, e), rel=1e-4)


def test_flat_buckets_are_exact_and_vectorise():
    edges = np.arange(380.0, 781.0, 10.0)
    p = np.full(edges.size - 1, 10.0)                 # 1 W m-2 nm-1 everywhere
    w = np.array([380.0, 780.0])
    assert pb.ppfd_from_buckets(edges, p) == pytest.approx(pf.ppfd(w, np.ones(2)), rel=1e-13)
    assert pb.ypf_from_buckets(edges, p) == pytest.approx(pf.ypf(w, np.ones(2)), rel=1e-12)
    per = pb.ypf_from_buckets(edges, np.stack([p, 2 * p]), per_bucket=True)
    assert per.shape == (2, edges.size - 1)
    np.testing.assert_allclose(per.sum(axis=-1), np.array([1.0, 2.0]) * pb.ypf_from_buckets(edges, p),
                               rtol=1e-13)
    # a bucket straddling 400 nm counts with its inside half, at the inside half's mean wavelength
    half = pb.ppfd_from_buckets([390.0, 410.0], [2.0])
    assert half == pytest.approx(405.0e-9 / HCN * 1e6, rel=1e-13)


def test_par_has_one_formula_for_buckets_and_trace_tallies():
    """core.plant.par is the one PAR photon flux: the bucket figures and the weights the tracer
    tallies per batch (TraceResult.ppf_umol_s, ppfd) are its own, bit for bit."""
    from greenflux.core.plant.par import par_fraction, par_photon_flux_umol_s, par_weights_umol_per_j
    from greenflux.core.results.result_plant import PLANT_FIGURES, plant_weights
    grid = SpectralGrid(380, 780, 20)
    p = np.random.default_rng(3).uniform(0.0, 2.0, (4, grid.n_buckets))
    assert np.array_equal(pb.ppfd_from_buckets(grid, p), par_photon_flux_umol_s(grid, p))
    assert np.array_equal(par_photon_flux_umol_s(grid, p), p @ par_weights_umol_per_j(grid))
    weights = plant_weights(grid)
    assert np.array_equal(weights[:, PLANT_FIGURES.index("ppf")], par_weights_umol_per_j(grid))
    assert np.array_equal(weights[:, PLANT_FIGURES.index("par_w")], par_fraction(grid))
    np.testing.assert_allclose(pb.par_w_m2_from_buckets(grid, p), p @ par_fraction(grid), rtol=1e-15)
    with pytest.raises(gf.InputError, match="bucket_w_m2"):
        pb.ppfd_from_buckets(grid, np.full(grid.n_buckets, np.nan))


# ---- PSS ---------------------------------------------------------------------------------------

def write_cross_sections(path, rows):
    path.write_text("# synthetic test table\nwavelength_nm,sigma_r,sigma_fr\n"
                    + "\n".join(",".join(str(v) for v in r) for r in rows) + "\n")
    return action_spectra.read_phytochrome_csv(path)


def test_pss_is_the_cross_section_weighted_photon_ratio(tmp_path):
    sigma = write_cross_sections(tmp_path / "flat.csv", [(300, 2.0, 1.0), (800, 2.0, 1.0)])
    w, e = random_spectrum(seed=5)
    assert pf.pss(w, e, sigma) == pytest.approx(2.0 / 3.0, rel=1e-13)
    # a narrow line at 660 nm sees sigma_R/(sigma_R + sigma_FR) at 660 nm of a linear table
    sigma = write_cross_sections(tmp_path / "ramp.csv", [(300, 1.0, 0.0), (800, 1.0, 1.0)])
    line_w, line_e = np.array([659.999, 660.0, 660.001]), np.array([0.0, 1.0, 0.0])
    fr = (660.0 - 300.0) / 500.0
    assert pf.pss(line_w, line_e, sigma) == pytest.approx(1.0 / (1.0 + fr), rel=1e-6)
    grid = SpectralGrid(300, 800, 5)
    p = grid.bucket_integrals(Spectrum(w, e))
    assert pb.pss_from_buckets(grid, p, sigma) == pytest.approx(pf.pss(w, e, sigma), rel=1e-4)


# Published PSS values for Mancinelli's (1994) cross-sections, computed by photobiologyPlants
# 0.6.1-1 (P. J. Aphalo; its user guide: cross-sections interpolated by cubic spline, integrals
# over 300-770 nm of photon irradiance), as collected in shared/reference/README.md.
def line(nm):
    return np.array([nm - 1e-3, nm, nm + 1e-3]), np.array([0.0, 1.0, 0.0])


@pytest.mark.parametrize("nm, published", [(660.0, 0.869649), (435.0, 0.3859998), (735.0, 0.01749967)])
def test_pss_of_monochromatic_light_against_photobiologyplants(nm, published):
    # 660 nm is a knot of the table (exact); 435 and 735 nm depend on the spline between knots
    assert pf.pss(*line(nm)) == pytest.approx(published, rel=1e-4)


def test_pss_of_dichromatic_red_far_red_against_photobiologyplants():
    """Red (660 nm) and far red (730 nm) lines in a photon ratio R:FR (the usual R:FR
    approximation of PSS): R:FR 1.15 gives 0.6919699, R:FR 0.01 gives 0.04747996."""
    sigma_r, sigma_fr = action_spectra.default_phytochrome_cross_sections()
    for ratio, published in ((1.15, 0.6919699), (0.01, 0.04747996)):
        n = np.array([ratio, 1.0])  # photons at 660 and 730 nm
        lines_nm = np.array([660.0, 730.0])
        value = np.sum(n * sigma_r(lines_nm)) / np.sum(n * (sigma_r(lines_nm) + sigma_fr(lines_nm)))
        assert value == pytest.approx(published, rel=1e-5)
        # and pf.pss on a spectrum of those two lines, given in W (E = N h c / λ per line)
        w = np.concatenate([line(660.0)[0], line(730.0)[0]])
        e = np.concatenate([line(660.0)[1] * ratio / 660.0, line(730.0)[1] / 730.0])
        assert pf.pss(w, e) == pytest.approx(published, rel=1e-4)


def test_pss_of_sunlight_against_photobiologyplants():
    """photobiology's simulated midsummer sunlight (sun.spct, Helsinki): Pfr/Ptot 0.68341."""
    t = action_spectra.read_table_csv(DATA / "sunlight_photobiology_sun_spct.csv",
                                      ("wavelength_nm", "e_irradiance_w_m2_nm", "q_irradiance_mol_m2_s_nm"))
    assert pf.pss(t["wavelength_nm"], t["e_irradiance_w_m2_nm"]) == pytest.approx(0.68341, abs=2e-4)


def test_a_sager_table_put_in_place_is_preferred(tmp_path, monkeypatch):
    flat = tmp_path / "sager1988_phytochrome.csv"
    write_cross_sections(flat, [(300, 3.0, 1.0), (800, 3.0, 1.0)])
    monkeypatch.setattr(action_spectra, "SAGER_PHYTOCHROME_FILE", flat)
    assert pf.pss(*line(735.0)) == pytest.approx(0.75, rel=1e-12)


# ---- DLI and uniformity --------------------------------------------------------------------------

def test_dli():
    # Snowden, Cope & Bugbee (2016) PLoS ONE 11(10):e0163121: 200 and 500 umol m-2 s-1 over a
    # 16 h photoperiod "associated with DLIs of 11.5 and 29 mol m-2 d-1" (rounded to 3 and 2 digits)
    dli = pf.dli_mol_m2_d(np.array([200.0, 500.0]), 16)
    np.testing.assert_allclose(dli, [11.52, 28.8], rtol=1e-14)
    assert dli[0] == pytest.approx(11.5, abs=0.05) and dli[1] == pytest.approx(29, abs=0.5)
    with pytest.raises(gf.InputError, match="photoperiod"):
        pf.dli_mol_m2_d(200.0, 25)


def test_uniformity():
    assert pf.uniformity([1.0, 2.0, 3.0]) == pytest.approx((0.5, 1.0 / 3.0))
    assert pf.uniformity(np.array([[1.0, np.nan], [3.0, 2.0]])) == pytest.approx((0.5, 1.0 / 3.0))
    lo_avg, lo_max = pf.uniformity([0.0, 0.0])
    assert np.isnan(lo_avg) and np.isnan(lo_max)
    for bad, why in (([], "empty"), ([np.nan, np.nan], "NaN"), ([1.0, -1.0], ">= 0"), ([1.0, np.inf], "finite")):
        with pytest.raises(gf.InputError, match=why):
            pf.uniformity(bad)


# ---- published values ----------------------------------------------------------------------------

def umol_per_joule_par(w, e):
    return pf.ppfd(w, e) / pf.par_w_m2(w, e)


def test_umol_per_joule_of_par_against_thimijan_and_heins():
    # Thimijan & Heins (1983) HortScience 18:818-822, conversion factors W m-2 (400-700 nm) ->
    # umol m-2 s-1: sun and sky (daylight) 4.57 (also McCree 1972, Agric. Meteorol. 10:443-453),
    # blue sky alone 4.24, high-pressure sodium 4.98, incandescent 5.0.
    d65 = umol_per_joule_par(*spd(colour.SDS_ILLUMINANTS["D65"]))
    # D65 (6504 K) is bluer than sun + sky, so it lies between the blue-sky and daylight factors,
    # near the latter: within 0.05 (1 %) of 4.57.  Computed: 4.528.
    assert 4.24 < d65 < 4.57 and d65 == pytest.approx(4.57, abs=0.05)
    # CIE A (2856 K Planckian) for incandescent, published to two digits: 5.0 +- 0.05. Computed 5.013.
    assert umol_per_joule_par(*spd(colour.SDS_ILLUMINANTS["A"])) == pytest.approx(5.0, abs=0.05)
    # HPS lamps differ in pressure and ballast (colour-science's "Super HPS" gives 5.04), so 2 %:
    # 4.98 +- 0.1. Computed: 4.899 (colour HPS), 4.904 (CIE HP1).
    for sd in (colour.SDS_LIGHT_SOURCES["HPS"], colour.SDS_ILLUMINANTS["HP1"]):
        assert umol_per_joule_par(*spd(sd)) == pytest.approx(4.98, abs=0.1)


def test_red_far_red_of_daylight_against_smith():
    # Smith (1982) Annu. Rev. Plant Physiol. 33:481-518: R:FR (655-665 / 725-735 nm photons) of
    # daylight 1.15, with a spread of about +-0.1 over weather and solar elevation. D65 is a
    # statistical daylight model (10 nm data interpolated to 5 nm) that does not resolve the
    # 720-735 nm water band, so +- 0.15. Computed: 1.046.
    assert pf.red_far_red(*spd(colour.SDS_ILLUMINANTS["D65"])) == pytest.approx(1.15, abs=0.15)


def astm_g173_global():
    """ASTM G173 global tilt spectrum: pvlib if importable, else the project's preset file."""
    try:
        import pvlib
        g = pvlib.spectrum.get_reference_spectra(standard="ASTM G173-03")["global"]
        return np.asarray(g.index, float), np.asarray(g.values, float)
    except ImportError:
        pass
    path = REPO / "presets" / "lamps" / "daylight" / "astm_g173_global.csv"
    if not path.is_file():
        pytest.skip(f"no ASTM G173 spectrum: pvlib is not installed and {path.relative_to(REPO)} "
                    "does not exist yet")
    s = read_spectrum_csv(path)
    return s.wavelengths_nm, s.values


def test_astm_g173_global_against_published_daylight_values():
    w, e = astm_g173_global()
    # Thimijan & Heins (1983) daylight 4.57; G173 is a clear-sky sun + sky spectrum (AM1.5, 37 deg
    # tilt), so within 0.05 as for D65.  Smith (1982) daylight R:FR 1.15 +- 0.15 as above.
    # Computed: 4.601 umol/J, R:FR 1.097 (and PPFD 1978 umol m-2 s-1 for the 1000 W m-2 spectrum).
    assert umol_per_joule_par(w, e) == pytest.approx(4.57, abs=0.05)
    assert pf.red_far_red(w, e) == pytest.approx(1.15, abs=0.15)


