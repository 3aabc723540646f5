"""PROSPECT-D against an independent implementation (the authors' Fortran, via xleaf), its pieces
against direct numerical integration, physical trends, input checks and the UV extension."""

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad

from greenflux.core.errors import InputError
from greenflux.core.optics.prospect import (PARAMETER_RANGES, LeafOptics, interface_transmissivity,
                                     layer_transmissivity, prospect_d, prospect_d_coefficients)
from greenflux.core.spectra.spectrum import SpectralGrid

REFERENCE_CSV = Path(__file__).parents[1] / "data" / "prospect_d_reference.csv"


def _read_reference():
    """{set name: (parameters, wavelengths_nm, R, T)} from tools/make_prospect_reference.py."""
    sets, names, rows = {}, None, []
    for line in REFERENCE_CSV.read_text().splitlines():
        if line.startswith("# set "):
            name, *pairs = line[len("# set "):].split()
            sets[name] = {k: float(v) for k, v in (p.split("=") for p in pairs)}
        elif line.startswith("#"):
            continue
        elif names is None:
            names = line.split(",")
        else:
            rows.append([float(x) for x in line.split(",")])
    columns = dict(zip(names, np.array(rows).T))
    return {name: (params, columns["wavelength_nm"], columns[f"R_{name}"], columns[f"T_{name}"])
            for name, params in sets.items()}


REFERENCE = _read_reference()


def test_reference_covers_the_required_leaf_types():
    assert {"typical", "high_cab", "anthocyanin_rich", "senescent_brown", "high_n"} <= set(REFERENCE)
    assert "xleaf" in REFERENCE_CSV.read_text().split("\nwavelength_nm", 1)[0]


@pytest.mark.parametrize("name", sorted(REFERENCE))
def test_matches_independent_implementation(name):
    params, wavelengths, r_ref, t_ref = REFERENCE[name]
    leaf = prospect_d(**params)
    np.testing.assert_array_equal(leaf.wavelengths, wavelengths)
    assert np.max(np.abs(leaf.reflectance - r_ref)) <= 1e-4
    assert np.max(np.abs(leaf.transmittance - t_ref)) <= 1e-4


def test_shape_and_read_only():
    leaf = prospect_d()
    assert leaf.wavelengths.dtype == np.float64
    np.testing.assert_array_equal(leaf.wavelengths, np.arange(400.0, 2501.0))
    assert leaf.reflectance.shape == leaf.transmittance.shape == (2101,)
    with pytest.raises(ValueError):
        leaf.reflectance[0] = 0.5
    assert leaf.parameters.as_dict() == {"n": 1.5, "cab": 40.0, "car": 8.0, "anth": 0.0,
                                         "cbrown": 0.0, "cw": 0.01, "cm": 0.009}


EXTREMES = [dict(n=lo_n, cab=c, car=c / 3, anth=a, cbrown=b, cw=w, cm=m)
            for lo_n in (1.0, 4.0) for c in (0.0, 150.0) for a in (0.0, 50.0)
            for b in (0.0, 5.0) for w in (0.0, 0.1) for m in (0.0, 0.05)]


@pytest.mark.parametrize("alpha_deg", [40.0, 90.0, 5.0])
def test_energy_conservation_over_the_parameter_box(alpha_deg):
    for params in EXTREMES + [p for p, *_ in REFERENCE.values()]:
        leaf = prospect_d(**params, alpha_deg=alpha_deg)
        r, t = leaf.reflectance, leaf.transmittance
        assert np.all(np.isfinite(r)) and np.all(np.isfinite(t)), params
        assert r.min() >= 0.0 and t.min() >= 0.0, params
        assert np.max(r + t) <= 1.0 + 1e-12, params


def test_lossless_leaf_scatters_everything():
    leaf = prospect_d(n=2.0, cab=0, car=0, cw=0, cm=0)
    np.testing.assert_allclose(leaf.reflectance + leaf.transmittance, 1.0, atol=1e-12)


def _at(leaf, nm):
    return np.flatnonzero(leaf.wavelengths == nm)[0]


def test_more_chlorophyll_darkens_the_red():
    leaves = [prospect_d(cab=c) for c in (10, 40, 80)]
    r = [leaf.reflectance[_at(leaf, 670)] for leaf in leaves]
    t = [leaf.transmittance[_at(leaf, 670)] for leaf in leaves]
    assert r[0] > r[1] > r[2] and t[0] > t[1] > t[2]


@pytest.mark.parametrize("nm", [1450, 1940])
def test_water_absorbs_in_its_bands(nm):
    dry, wet = prospect_d(cw=0.005), prospect_d(cw=0.03)
    assert wet.absorptance[_at(wet, nm)] > dry.absorptance[_at(dry, nm)] + 0.1


def test_anthocyanin_absorbs_green_and_brown_pigment_everywhere_visible():
    green, red = prospect_d(anth=0), prospect_d(anth=15)
    assert red.absorptance[_at(red, 550)] > green.absorptance[_at(green, 550)] + 0.05
    brown = prospect_d(cbrown=1.0)
    assert np.all(brown.absorptance[:300] > green.absorptance[:300])


@pytest.mark.parametrize("alpha_deg,n", [(40.0, 1.5), (90.0, 1.5), (40.0, 1.3), (90.0, 1.42)])
def test_interface_transmissivity_is_the_fresnel_mean_over_the_cone(alpha_deg, n):
    """Stern's closed form against direct integration of unpolarised Fresnel transmittance over
    the cone, weighted for isotropic radiance (cos theta sin theta)."""
    def fresnel_t(theta):
        sin_t = np.sin(theta) / n
        cos_t = np.sqrt(1 - sin_t ** 2)
        cos_i = np.cos(theta)
        rs = ((cos_i - n * cos_t) / (cos_i + n * cos_t)) ** 2
        rp = ((cos_t - n * cos_i) / (cos_t + n * cos_i)) ** 2
        return 1 - 0.5 * (rs + rp)
    a = np.radians(alpha_deg)
    expected = quad(lambda th: fresnel_t(th) * np.sin(2 * th), 0, a)[0] / np.sin(a) ** 2
    assert interface_transmissivity(alpha_deg, n) == pytest.approx(expected, abs=1e-9)


@pytest.mark.parametrize("k", [1e-6, 0.05, 1.0, 7.0, 40.0])
def test_layer_transmissivity_is_the_diffuse_beer_lambert_mean(k):
    expected = 2 * quad(lambda mu: mu * np.exp(-k / mu), 0, 1, epsabs=1e-14)[0]
    assert layer_transmissivity(k) == pytest.approx(expected, rel=1e-9, abs=1e-15)
    assert layer_transmissivity(0.0) == 1.0


@pytest.mark.parametrize("name", list(PARAMETER_RANGES))
def test_out_of_range_parameters_are_named(name):
    low, high, _ = PARAMETER_RANGES[name]
    for bad in (low - 0.5, high * 2 + 1, float("nan"), "40", True):
        with pytest.raises(InputError, match=f"parameter {name}"):
            prospect_d(**{name: bad})


@pytest.mark.parametrize("alpha_deg", [0.0, -10.0, 90.5, "40"])
def test_bad_incidence_angle(alpha_deg):
    with pytest.raises(InputError, match="alpha_deg"):
        prospect_d(alpha_deg=alpha_deg)


def test_uv_extension_holds_the_400_nm_values():
    plain, extended = prospect_d(cab=30), prospect_d(cab=30, extend_below_400_nm=True)
    np.testing.assert_array_equal(extended.wavelengths, np.arange(300.0, 2501.0))
    np.testing.assert_array_equal(extended.reflectance[100:], plain.reflectance)
    np.testing.assert_array_equal(extended.transmittance[100:], plain.transmittance)
    assert np.all(extended.reflectance[:100] == plain.reflectance[0])
    assert np.all(extended.transmittance[:100] == plain.transmittance[0])
    assert extended.extended_below_400_nm and not plain.extended_below_400_nm


def test_material_passes_validation_on_the_default_grid():
    grid = SpectralGrid(300, 800, 5)
    for extend in (False, True):
        optics = prospect_d(extend_below_400_nm=extend).material("leaf").bucket_optics(grid)
        uv = grid.centres_nm < 400
        assert np.all(optics[~uv] > 0)
        # Without the extension the leaf is black in the UV: GreenFlux's zero-outside rule.
        assert np.all(optics[uv] > 0) if extend else np.all(optics[uv] == 0)
    front, back = prospect_d(), prospect_d(n=2.5, cab=30)
    two_sided = front.material("two-sided", abaxial=back).bucket_optics(grid)
    assert not np.allclose(two_sided[:, 0], two_sided[:, 2])
    with pytest.raises(InputError, match="abaxial"):
        front.material("x", abaxial="lower")


def test_spectra_and_par_absorptance():
    leaf = prospect_d()
    r = leaf.reflectance_spectrum()
    assert r(550.0) == pytest.approx(leaf.reflectance[150])
    assert leaf.transmittance_spectrum("t").name == "t"
    assert 0.8 < leaf.mean_absorptance() < 0.95
    with pytest.raises(InputError, match="outside"):
        leaf.mean_absorptance((100, 200))
    assert isinstance(leaf, LeafOptics) and "cab=40" in repr(leaf)


def test_coefficient_file_errors_name_file_line_and_column(tmp_path):
    good = prospect_d_coefficients()
    assert good.shape == (2101, 8) and not good.flags.writeable
    source = (Path(__file__).parents[2] / "presets" / "leaves" /
              "prospect_d_coefficients.csv").read_text().splitlines()
    header = next(i for i, line in enumerate(source) if not line.startswith("#"))
    broken = list(source)
    cells = broken[header + 5].split(",")
    cells[2] = "-0.1"
    broken[header + 5] = ",".join(cells)
    path = tmp_path / "coefficients.csv"
    path.write_text("\n".join(broken) + "\n")
    with pytest.raises(InputError, match=rf"coefficients\.csv.*line {header + 6}.*k_cab"):
        prospect_d_coefficients(path)
    path.write_text("\n".join(source[:-1]) + "\n")
    with pytest.raises(InputError, match="400...2500 nm"):
        prospect_d_coefficients(path)
