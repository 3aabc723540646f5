"""Bundled daylight spectra (core/daylight/daylight_spectra.py, presets/lamps/daylight/*.csv)."""

import warnings

import numpy as np
import pytest

from greenflux.core.daylight.daylight_spectra import (DAYLIGHT_DIR, daylight_spectrum, daylight_spectrum_names,
                                     daylight_spectrum_unit)
from greenflux.core.errors import InputError
from greenflux.core.spectra.spectrum import Spectrum

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    import colour
    import pvlib


def test_g173_integrals_are_the_standards():
    """ASTM G173-03 states integrated irradiances over 280-4000 nm of 1000.4 W/m^2
    (global tilt), 900.1 W/m^2 (direct normal + circumsolar) and 1348.0 W/m^2 (extraterrestrial),
    as also given by NREL's description of the AM1.5 reference spectra."""
    assert daylight_spectrum("astm_g173_global").integral() == pytest.approx(1000.4, abs=0.1)
    assert daylight_spectrum("astm_g173_direct").integral() == pytest.approx(900.1, abs=0.1)
    assert daylight_spectrum("astm_g173_extraterrestrial").integral() == pytest.approx(
        1348.0, abs=0.1)
    diffuse = daylight_spectrum("astm_g173_diffuse")
    assert diffuse.integral() == pytest.approx(1000.37 - 900.14, abs=0.1)
    assert np.all(diffuse.values >= 0.0)


def test_files_hold_pvlib_and_colour_values():
    table = pvlib.spectrum.get_reference_spectra(standard="ASTM G173-03")
    for part in ("global", "direct", "extraterrestrial"):
        s = daylight_spectrum(f"astm_g173_{part}")
        np.testing.assert_array_equal(s.wavelengths_nm, table.index.to_numpy(float))
        np.testing.assert_allclose(s.values, table[part].to_numpy(float), rtol=1e-8)
    diffuse = np.clip(table["global"].to_numpy() - table["direct"].to_numpy(), 0.0, None)
    np.testing.assert_allclose(daylight_spectrum("astm_g173_diffuse").values, diffuse,
                               rtol=1e-8, atol=1e-25)
    d65 = colour.SDS_ILLUMINANTS["D65"]
    s = daylight_spectrum("cie_d65")
    np.testing.assert_array_equal(s.wavelengths_nm, d65.wavelengths)
    np.testing.assert_allclose(s.values, d65.values, rtol=1e-8)
    assert s(560.0) == pytest.approx(100.0)


def test_headers_state_unit_standard_and_source():
    for name in daylight_spectrum_names():
        header = (DAYLIGHT_DIR / f"{name}.csv").read_text().split("wavelength_nm,value")[0]
        assert "Units:" in header and "Standard:" in header and "Source:" in header
        assert daylight_spectrum_unit(name).split(" (")[0] in header
    g173 = (DAYLIGHT_DIR / "astm_g173_global.csv").read_text()
    assert f"pvlib {pvlib.__version__}" in g173 and "W m^-2 nm^-1" in g173
    assert f"colour-science {colour.__version__}" in (DAYLIGHT_DIR / "cie_d65.csv").read_text()


def test_loaded_once_and_read_only():
    a = daylight_spectrum("astm_g173_global")
    assert isinstance(a, Spectrum) and a is daylight_spectrum("astm_g173_global")
    assert not a.values.flags.writeable


def test_errors_name_the_file_or_the_name(tmp_path):
    with pytest.raises(InputError, match="choose one of"):
        daylight_spectrum("am0")
    with pytest.raises(InputError, match="cie_d65.csv"):
        daylight_spectrum("cie_d65", directory=tmp_path)
    (tmp_path / "cie_d65.csv").write_text("# Units: relative\nwavelength_nm,value\n300,1\n"
                                          "400,-2\n780,3\n")
    with pytest.raises(InputError, match=r"cie_d65\.csv.*negative"):
        daylight_spectrum("cie_d65", directory=tmp_path)
    (tmp_path / "astm_g173_global.csv").write_text("# Units: relative\n280,1\n4000,2\n")
    with pytest.raises(InputError, match=r"astm_g173_global\.csv.*unit"):
        daylight_spectrum("astm_g173_global", directory=tmp_path)
    (tmp_path / "astm_g173_direct.csv").write_text("280,1\n300,x\n")
    with pytest.raises(InputError, match=r"astm_g173_direct\.csv', line 2"):
        daylight_spectrum("astm_g173_direct", directory=tmp_path)
