"""Spectrum CSV files, named presets, and PAR photon flux from bucket spectra."""

import numpy as np
import pytest

import greenflux as gf
from greenflux.core import spectrum_presets
from greenflux.core.par import par_photon_flux_umol_s
from greenflux.core.spectrum_io import read_spectrum_csv, write_spectrum_csv
from greenflux.core.units import umol_per_joule


def test_csv_round_trip_with_comments_and_header(tmp_path):
    s = gf.Spectrum([400.0, 500.0, 650.5], [0.1, 0.25, 0.05], name="x")
    path = tmp_path / "leaf.csv"
    write_spectrum_csv(path, s, header="measured by nobody\nunits: fraction")
    back = read_spectrum_csv(path)
    assert back.name == "leaf" and np.allclose(back.wavelengths_nm, s.wavelengths_nm)
    assert np.allclose(back.values, s.values)


@pytest.mark.parametrize("text, match", [
    ("wavelength,value\n400,0.1\n500,abc\n", r"line 3: expected 'wavelength_nm, value'"),
    ("400,0.1\n", "at least two"),
    ("400,0.1\n390,0.2\n", "increasing"),
    ("400 0.1\n500\n", "line 2"),
])
def test_malformed_csv_names_file_and_line(tmp_path, text, match):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(gf.InputError, match="bad.csv") as info:
        read_spectrum_csv(path)
    assert info.match(match)


def test_missing_file_is_named(tmp_path):
    with pytest.raises(gf.InputError, match="nope.csv.*does not exist"):
        read_spectrum_csv(tmp_path / "nope.csv")


def test_presets_come_from_colour_science():
    names = spectrum_presets.lamp_spectrum_names()
    assert "HPS" in names and "CIE D65" in names and names[0] == spectrum_presets.EQUAL_ENERGY
    hps = spectrum_presets.lamp_spectrum("HPS")
    assert hps.wavelengths_nm[0] <= 400 and hps.integral() > 0
    assert spectrum_presets.lamp_spectrum(spectrum_presets.EQUAL_ENERGY) is None
    foliage = spectrum_presets.reflectance("foliage")
    assert 0 < foliage.values.max() < 1
    with pytest.raises(gf.InputError, match="unknown"):
        spectrum_presets.lamp_spectrum("Sodium 9000")


def test_par_photon_flux_counts_only_400_to_700_nm():
    grid = gf.SpectralGrid(300, 800, 50)   # buckets 300-350 ... 750-800: 400-700 are whole buckets
    power = np.ones(grid.n_buckets)
    inside = (grid.centres_nm > 400) & (grid.centres_nm < 700)
    expected = np.sum(umol_per_joule(grid.centres_nm[inside]))
    assert par_photon_flux_umol_s(grid, power) == pytest.approx(expected, rel=1e-12)
    straddling = gf.SpectralGrid(380, 720, 20)  # 380-400 and 700-720 outside; all others inside
    assert par_photon_flux_umol_s(straddling, np.ones(17)) == pytest.approx(
        np.sum(umol_per_joule(straddling.centres_nm[1:-1])), rel=1e-12)
    half = gf.SpectralGrid(390, 410, 20)  # half of the one bucket is PAR, photons at 405 nm
    assert par_photon_flux_umol_s(half, np.array([2.0])) == pytest.approx(umol_per_joule(405.0), rel=1e-12)
