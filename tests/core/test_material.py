"""Materials: per-side reflectance/transmittance on the grid and their checks (core/optics/material.py)."""

import numpy as np
import pytest

from greenflux.core.errors import InputError
from greenflux.core.optics.material import Material
from greenflux.core.spectra.spectrum import SpectralGrid, Spectrum

GRID = SpectralGrid(300, 800, 5)


def test_default_material_is_grey_and_opaque():
    m = Material("concrete")
    optics = m.bucket_optics(GRID)
    assert optics.shape == (100, 4) and optics.dtype == np.float64
    np.testing.assert_array_equal(optics, np.tile([0.5, 0.0, 0.5, 0.0], (100, 1)))
    assert m.is_grey(GRID) and not m.has_transmission(GRID)
    assert m.reflectance_back == 0.5 and m.transmittance_back == 0.0


def test_front_and_back_columns():
    m = Material("film", 0.1, 0.8, reflectance_back=0.2, transmittance_back=0.7)
    np.testing.assert_array_equal(m.bucket_optics((300, 800, 5))[7], [0.1, 0.8, 0.2, 0.7])
    assert m.has_transmission(GRID) and m.is_grey(GRID)
    assert Material("back-only", 0.1, 0.0, transmittance_back=0.3).has_transmission(GRID)


def test_spectral_columns_are_bucket_means():
    r = Spectrum([350, 500, 750], [0.05, 0.5, 0.3], name="leaf R")
    t = Spectrum([350, 500, 750], [0.02, 0.4, 0.5], name="leaf T")
    m = Material("leaf", r, t)
    optics = m.bucket_optics(GRID)
    np.testing.assert_allclose(optics[:, 0], GRID.bucket_means(r), rtol=1e-15)
    np.testing.assert_allclose(optics[:, 3], GRID.bucket_means(t), rtol=1e-15)
    assert optics[0, 0] == 0.0  # below 350 nm: zero outside the defined range
    assert not m.is_grey(GRID) and m.has_transmission(GRID)


def test_bucket_optics_returns_a_fresh_array():
    m = Material("glass", 0.08, 0.9)
    a = m.bucket_optics(GRID)
    a[:] = 7.0
    assert m.bucket_optics(GRID)[0, 1] == 0.9


@pytest.mark.parametrize("kwargs, match", [
    ({"reflectance": "0.5"}, r"material 'm' reflectance must be a number in \[0, 1\] or a Spectrum"),
    ({"transmittance_back": [0.1]}, r"material 'm' transmittance_back must be a number"),
    ({"reflectance_back": True}, r"material 'm' reflectance_back must be a number"),
    ({"transmittance": 1.5}, r"material 'm' transmittance = 1\.5 is not within \[0, 1\]"),
    ({"reflectance": np.nan}, r"material 'm' reflectance = nan"),
    ({"reflectance": 0.6, "transmittance": 0.5},
     r"'m' front side: reflectance \+ transmittance = 0\.6 \+ 0\.5 = 1\.1 exceeds 1"),
    ({"reflectance": 0.3, "transmittance": 0.3, "transmittance_back": 0.8},
     r"'m' back side: reflectance_back \+ transmittance_back"),
])
def test_constructor_errors_name_material_and_field(kwargs, match):
    with pytest.raises(InputError, match=match):
        Material("m", **kwargs)


def test_name_must_be_a_string():
    with pytest.raises(InputError, match="material name"):
        Material("")


def test_sum_above_one_names_the_wavelength():
    r = Spectrum([300, 600, 800], [0.2, 0.7, 0.2], name="bump")
    with pytest.raises(InputError, match=r"'bump leaf' front side: reflectance \+ transmittance "
                                         r"= 0\.7 \+ 0\.4 = 1\.1 at 600 nm exceeds 1"):
        Material("bump leaf", r, 0.4, transmittance_back=0.0).bucket_optics(
            SpectralGrid(300, 800, 100))


def test_spike_hidden_by_bucket_averaging_is_still_caught():
    r = Spectrum([300, 551.9, 552.0, 552.1, 800], [0.1, 0.1, 0.95, 0.1, 0.1], name="spiky")
    assert np.all(GRID.bucket_means(r) + 0.5 <= 1.0)  # the bucket means alone look fine
    with pytest.raises(InputError, match=r"'greenhouse film' front side: reflectance \+ "
                                         r"transmittance = 0\.95 \+ 0\.5 = 1\.45 at 552 nm"):
        Material("greenhouse film", r, 0.5).bucket_optics(GRID)


def test_back_side_spectrum_errors_name_side_and_field():
    t_back = Spectrum([300, 640, 800], [0.1, 1.2, 0.1], name="bad back")
    with pytest.raises(InputError, match=r"'screen' back side: transmittance_back = 1\.2 at "
                                         r"640 nm is not within \[0, 1\]"):
        Material("screen", 0.0, 0.1, transmittance_back=t_back).bucket_optics(GRID)
    r_neg = Spectrum([300, 420, 800], [0.1, -0.05, 0.1])
    with pytest.raises(InputError, match=r"'screen' front side: reflectance = -0\.05 at 420 nm"):
        Material("screen", r_neg).bucket_optics(GRID)


def test_only_the_grid_range_is_checked():
    # A bad sample at 900 nm lies outside a 300-800 nm trace; interpolated to 800 nm it is valid.
    r = Spectrum([300, 790, 900], [0.5, 0.5, 1.5])
    m = Material("uv-blind", r, 0.2)
    assert m.bucket_optics(GRID)[-1, 0] <= 1.0
    with pytest.raises(InputError, match=r"'uv-blind' front side: reflectance = 1\.5 at 900 nm"):
        m.bucket_optics(SpectralGrid(300, 900, 10))


def test_grey_detection():
    flat = Spectrum([300, 800], [0.3, 0.3])
    assert Material("flat", flat, flat).is_grey(GRID)
    assert Material("flat", flat).is_grey(SpectralGrid(400, 700, 10))
    assert not Material("short", Spectrum([400, 800], [0.3, 0.3])).is_grey(GRID)  # zero < 400 nm
    assert not Material("sloped", Spectrum([300, 800], [0.2, 0.3])).is_grey(GRID)
    assert Material("two-faced", 0.3, reflectance_back=0.4).is_grey(GRID)  # columns constant


def test_transmission_outside_grid_does_not_count():
    t = Spectrum([850, 900], [0.5, 0.5])
    assert not Material("ir-window", 0.1, t).has_transmission(GRID)


def test_repr_names_material_and_differing_back():
    assert repr(Material("glass", 0.08, 0.9)) == (
        "Material('glass', reflectance=0.08, transmittance=0.9)")
    assert "reflectance_back=0.2" in repr(Material("film", 0.1, 0.8, reflectance_back=0.2))
