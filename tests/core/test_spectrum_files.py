"""Spectrum CSV files, named presets, and PAR photon flux from bucket spectra."""

import numpy as np
import pytest

import greenflux as gf
from greenflux.core.spectra import spectrum_presets
from greenflux.core.errors import InputError
from greenflux.core.plant.par import par_photon_flux_umol_s
from greenflux.core.spectra.spectrum_io import read_spectrum_csv, write_spectrum_csv
from greenflux.core.spectra.units import umol_per_joule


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


# ---- separators and decimal marks (issue 12, defect 7) -------------------------------------------

@pytest.mark.parametrize("text", [
    "wavelength_nm;value\n400;0,5\n500;1,25\n650,5;2E-3\n",  # a spreadsheet in much of Europe
    "400;0.5\n500;1.25\n650.5;2e-3\n",
    "wavelength_nm\tvalue\n400\t0,5\n500\t1,25\n650,5\t0,002\n",
    "400\t0.5\n500\t1.25\n650.5\t0.002\n",
    "400,0.5\n500, 1.25\n650.5 ,0.002\n",
    "400 0.5\n500   1.25\n 650.5  0.002 \n",
    " 400 ; 0,5 \n500;1,25;\n650,5;0,002;;\n",  # empty trailing fields: a spreadsheet's empty columns
])
def test_separators_and_decimal_marks_are_read_as_written(tmp_path, text):
    path = tmp_path / "spd.csv"
    path.write_text(text)
    s = read_spectrum_csv(path)
    assert list(s.wavelengths_nm) == [400.0, 500.0, 650.5] and list(s.values) == [0.5, 1.25, 0.002]


@pytest.mark.parametrize("text, match", [
    # a decimal comma in a comma-separated file: three fields, not 400 nm and 0
    ("400,0,5\n500,1,25\n",
     r"line 1: expected 'wavelength_nm, value' \(two fields\), found 3 in '400,0,5'.*decimal comma"),
    ("400;0,5;7\n500;1;7\n", r"line 1: expected 'wavelength_nm, value' \(two fields\), found 3 in '400;0,5;7'"),
    ("400\t0.5\t9\n500\t1\t9\n", r"line 1: expected 'wavelength_nm, value' \(two fields\), found 3"),
    ("400;0,5\n500,0.7\n", r"line 2: fields separated by ',', but line 1 by ';'"),
    ("400\t0,5\n500;0,7\n", r"line 2: fields separated by ';', but line 1 by tabs"),
    ("400;0,5\n500;0.7\n", r"line 2: a decimal point in '0.7', but decimal commas on line 1"),
    ("400;1.000,5\n500;2\n", r"line 1: .*'1.000,5' is not a number"),
    ("400;0,5,1\n500;2\n", r"line 1: .*'0,5,1' is not a number"),
    ("400|0.5\n500|0.7\n", r"line 1: expected 'wavelength_nm, value' \(two fields\), found 1 in '400\|0.5'"),
    ("400;nan\n500;1\n", r"line 1: .*'nan' is not a number"),
    ("400;1_0\n500;1\n", r"line 1: .*'1_0' is not a number"),
    ("400 0,5\n500 0,7\n", r"line 1: .*'400 0' is not a number"),
])
def test_ambiguous_or_unknown_layouts_are_refused_with_what_was_found(tmp_path, text, match):
    path = tmp_path / "odd.csv"
    path.write_text(text)
    with pytest.raises(gf.InputError, match=r"odd\.csv'?, ") as info:
        read_spectrum_csv(path)
    assert info.match(match)


def test_quoted_line_is_short_and_printable(tmp_path):
    path = tmp_path / "long.csv"
    path.write_text("400,0.1\n500," + "\x07" * 10_000 + "\n")
    with pytest.raises(gf.InputError, match=r"long\.csv'?, line 2") as info:
        read_spectrum_csv(path)
    assert len(str(info.value)) < 300 + len(str(path)) and "\x07" not in str(info.value)


def test_a_spectrum_file_above_the_size_limit_is_refused_unread(tmp_path, monkeypatch):
    from greenflux.core.spectra import spectrum_io
    path = tmp_path / "big.csv"
    path.write_text("wavelength_nm,value\n" + "".join(f"{400 + i * 1e-3:.3f},1\n" for i in range(2000)))
    monkeypatch.setattr(spectrum_io, "MAX_DATA_FILE_BYTES", path.stat().st_size - 1)
    with pytest.raises(InputError, match=r"big\.csv.*bytes.*read up to"):
        read_spectrum_csv(path)
    monkeypatch.setattr(spectrum_io, "MAX_DATA_FILE_BYTES", path.stat().st_size)
    assert len(read_spectrum_csv(path).wavelengths_nm) == 2000
