"""The lamp library (core/light/lamp_presets.py, presets/lamps/, tools/build_lamp_presets.py)."""

import importlib.util
import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from greenflux.core.errors import InputError
from greenflux.core.light.lamp_output import ppf_per_watt_umol_j
from greenflux.core.light.lamp_presets import LAMP_PRESETS_DIR, LampPreset, lamp_preset, lamp_presets
from greenflux.core.plant.par import par_photon_flux_umol_s
from greenflux.core.light.photometric_lamp import PhotometricLamp
from greenflux.core.light.photometry_files import read_photometry
from greenflux.core.spectra.spectrum import SpectralGrid

ROOT = Path(__file__).resolve().parents[2]
LUMINAIRES = {"hps_1000w_reflector", "hps_600w_reflector", "cmh_315w", "led_white_toplight",
              "led_red_blue_toplight", "led_far_red_toplight", "led_interlighting_bar"}
DAYLIGHT = {"cie_d65", "astm_g173_global"}
GRID = SpectralGrid(300, 800, 5)


def _close(a, b, rel=0.005):
    return abs(a - b) <= rel * abs(b)


def test_library_lists_every_preset_by_kind():
    assert set(lamp_presets()) == LUMINAIRES | DAYLIGHT
    assert lamp_presets() == sorted(lamp_presets())
    assert set(lamp_presets("luminaire")) == LUMINAIRES
    assert set(lamp_presets("daylight")) == DAYLIGHT
    with pytest.raises(InputError, match="kind"):
        lamp_presets("sun")


@pytest.mark.parametrize("name", sorted(LUMINAIRES | DAYLIGHT))
def test_every_preset_loads_once(name):
    preset = lamp_preset(name)
    assert isinstance(preset, LampPreset) and preset.name == name
    assert preset.kind in ("luminaire", "daylight") and preset.description
    assert preset.metadata["provenance"] and preset.metadata["references"]
    assert (preset.photometry is None) == (preset.kind == "daylight")
    assert preset.path == (LAMP_PRESETS_DIR / name).resolve()
    assert lamp_preset(name) is preset  # cached
    with pytest.raises(AttributeError):
        preset.name = "other"  # frozen


@pytest.mark.parametrize("name", sorted(LUMINAIRES))
def test_luminaire_figures_agree(name):
    preset = lamp_preset(name)
    m, spd = preset.metadata, preset.spectrum
    assert _close(m["radiant_power_w"] * ppf_per_watt_umol_j(spd), m["ppf_umol_s"])
    assert _close(m["efficacy_umol_j"], m["ppf_umol_s"] / m["electrical_w"], 1e-9)
    ies = read_photometry(preset.path / m["photometry_file"])
    assert _close(ies.luminous_flux_lm, m["luminous_flux_lm"])  # zonal integration of the file
    assert ies.stated_lamp_flux_lm == pytest.approx(m["luminous_flux_lm"])
    assert ies.input_power_w == m["electrical_w"]
    assert "not a manufacturer's measurement" in ies.keywords["OTHER"].replace("\n", " ")
    for key in ("TEST", "MANUFAC", "LUMCAT", "LUMINAIRE", "LAMP", "OTHER"):
        assert ies.keywords[key]
    w = spd.wavelengths_nm
    assert w[0] <= 380 and w[-1] >= 780 and np.all(spd.values >= 0)
    if "far_red" in name:
        assert spd(730.0) > 0.05 * spd.values.max()


def test_efficacies_are_of_their_period():
    """HPS 1000 W double-ended 1.7-1.9 umol/J, LED 2.5-3.5 umol/J (the sources in preset.json)."""
    assert 1.7 <= lamp_preset("hps_1000w_reflector").metadata["efficacy_umol_j"] <= 1.9
    for name in LUMINAIRES:
        if name.startswith("led_"):
            assert 2.5 <= lamp_preset(name).metadata["efficacy_umol_j"] <= 3.5


@pytest.mark.parametrize("name", sorted(LUMINAIRES))
def test_lamp_emits_the_stated_ppf(name):
    preset = lamp_preset(name)
    lamp = preset.lamp(position=(1.0, 2.0, 3.0))
    assert isinstance(lamp, PhotometricLamp) and lamp.name == name
    total = lamp.total_power_w(GRID)  # over the whole SPD, also what lies outside the grid
    assert _close(total, preset.metadata["radiant_power_w"])
    buckets = lamp.bucket_power_w(GRID)
    assert buckets.sum() <= total * (1 + 1e-9)
    assert _close(float(par_photon_flux_umol_s(GRID, buckets)), preset.metadata["ppf_umol_s"])


def test_output_keywords_replace_the_preset_ppf():
    preset = lamp_preset("led_red_blue_toplight")
    lamp = preset.lamp(electrical_w=300.0, efficacy_umol_j=2.0, name="half")
    assert lamp.name == "half" and lamp.output == {"electrical_w": 300.0, "efficacy_umol_j": 2.0}
    assert _close(lamp.total_power_w(GRID) * ppf_per_watt_umol_j(preset.spectrum), 600.0, 1e-9)
    assert preset.lamp(power=10.0).total_power_w(GRID) == 10.0
    with pytest.raises(InputError, match="watts"):
        preset.lamp(watts=10.0)


def test_daylight_is_a_spectrum_not_a_lamp():
    preset = lamp_preset("astm_g173_global")
    assert preset.spectrum.wavelengths_nm[0] == 280.0 and preset.metadata["irradiance_w_m2"] > 990
    with pytest.raises(InputError, match="SunLamp"):
        preset.lamp()


def test_unknown_name_lists_the_presets():
    with pytest.raises(InputError, match="unknown lamp preset 'hps_400w'.*hps_1000w_reflector"):
        lamp_preset("hps_400w")


def test_generator_reproduces_the_shipped_files(tmp_path):
    spec = importlib.util.spec_from_file_location("build_lamp_presets", ROOT / "tools" / "build_lamp_presets.py")
    builder = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(builder)
    names = builder.build(tmp_path)
    assert set(names) == LUMINAIRES | DAYLIGHT
    for name in names:
        written = sorted(p.name for p in (tmp_path / name).iterdir())
        shipped = sorted(p.name for p in (LAMP_PRESETS_DIR / name).iterdir())
        assert written == shipped, name
        for file in written:
            assert (tmp_path / name / file).read_bytes() == (LAMP_PRESETS_DIR / name / file).read_bytes(), \
                f"{name}/{file} differs: run tools/build_lamp_presets.py"


# --- broken copies -------------------------------------------------------------------------------

@pytest.fixture
def library(tmp_path):
    """A copy of one luminaire, one daylight preset and the daylight spectra, to break."""
    for name in ("hps_1000w_reflector", "cie_d65", "daylight"):
        shutil.copytree(LAMP_PRESETS_DIR / name, tmp_path / name)
    return tmp_path


def _edit(library, change, name="hps_1000w_reflector"):
    path = library / name / "preset.json"
    doc = json.loads(path.read_text(encoding="utf-8"))
    change(doc)
    path.write_text(json.dumps(doc), encoding="utf-8")


def test_copy_loads(library):
    assert lamp_presets(directory=library) == ["cie_d65", "hps_1000w_reflector"]
    assert lamp_preset("hps_1000w_reflector", library).photometry is not None


def test_bad_json_names_file_and_line(library):
    path = library / "hps_1000w_reflector" / "preset.json"
    path.write_text(path.read_text(encoding="utf-8").replace('"ppf_umol_s":', '"ppf_umol_s"'), encoding="utf-8")
    with pytest.raises(InputError, match=r"hps_1000w_reflector/preset\.json.*line \d+"):
        lamp_preset("hps_1000w_reflector", library)


def _scale(key, factor):
    return lambda d: d.update({key: d[key] * factor})


@pytest.mark.parametrize("change,field", [
    (lambda d: d.pop("ppf_umol_s"), "'ppf_umol_s' is missing"),
    (lambda d: d.pop("photometry_file"), "'photometry_file' is missing"),
    (lambda d: d.update(electrical_w="a lot"), "'electrical_w' must be a finite number"),
    (lambda d: d.update(ypf_umol_s=True), "'ypf_umol_s' must be a finite number"),
    (lambda d: d.update(efficacy_umol_j=-1.7), "'efficacy_umol_j' must be a finite number"),
    (_scale("radiant_power_w", 1.01), "'ppf_umol_s'"),
    (_scale("efficacy_umol_j", 1.01), "'efficacy_umol_j'"),
    (_scale("luminous_flux_lm", 1.01), "'luminous_flux_lm'"),
    (_scale("ypf_umol_s", 0.98), "'ypf_umol_s'"),
    (lambda d: d.update(name="hps"), "'name'"),
    (lambda d: d.update(kind="sun"), "'kind'"),
    (lambda d: d.update(spectrum_file="spectra.csv"), "'spectrum_file'"),
])
def test_bad_field_names_file_and_field(library, change, field):
    _edit(library, change)
    with pytest.raises(InputError, match=r"hps_1000w_reflector/preset\.json") as info:
        lamp_preset("hps_1000w_reflector", library)
    assert field in str(info.value)


def test_ppf_that_disagrees_with_the_spectrum_is_refused(library):
    """PPF and efficacy scaled together: still one another's, but not the SPD's and radiant power's."""
    _edit(library, lambda d: d.update(ppf_umol_s=d["ppf_umol_s"] * 1.01, efficacy_umol_j=d["efficacy_umol_j"] * 1.01))
    with pytest.raises(InputError, match=r"preset\.json'?: field 'ppf_umol_s' is .* gives .*\+1\.00 %"):
        lamp_preset("hps_1000w_reflector", library)


@pytest.mark.parametrize("file,pattern", [("spectrum.csv", r"spectrum\.csv"),
                                          ("hps_1000w_reflector.ies", r"hps_1000w_reflector\.ies")])
def test_missing_data_file_names_it(library, file, pattern):
    (library / "hps_1000w_reflector" / file).unlink()
    with pytest.raises(InputError, match=pattern):
        lamp_preset("hps_1000w_reflector", library)


def test_broken_spectrum_names_file_and_line(library):
    path = library / "hps_1000w_reflector" / "spectrum.csv"
    path.write_text(path.read_text().replace("\n500,", "\n500;;x,"), encoding="utf-8")
    with pytest.raises(InputError, match=r"spectrum\.csv.*line \d+"):
        lamp_preset("hps_1000w_reflector", library)


def test_short_spectrum_is_refused(library):
    path = library / "hps_1000w_reflector" / "spectrum.csv"
    lines = [line for line in path.read_text().splitlines() if not line.startswith(("77", "78"))]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    with pytest.raises(InputError, match=r"'spectrum_file'.*380-780 nm"):
        lamp_preset("hps_1000w_reflector", library)


def test_truncated_ies_names_file(library):
    path = library / "hps_1000w_reflector" / "hps_1000w_reflector.ies"
    path.write_text(path.read_text()[:3000], encoding="utf-8")
    with pytest.raises(InputError, match=r"hps_1000w_reflector\.ies"):
        lamp_preset("hps_1000w_reflector", library)


def test_ies_scaled_away_from_the_preset_flux_is_refused(library):
    path = library / "hps_1000w_reflector" / "hps_1000w_reflector.ies"
    lines = path.read_text().splitlines()
    tilt = next(i for i, line in enumerate(lines) if line.startswith("TILT="))
    fields = lines[tilt + 1].split()
    fields[2] = "1.02"  # candela multiplier
    lines[tilt + 1] = " ".join(fields)
    path.write_text("\r\n".join(lines) + "\r\n", encoding="utf-8")
    with pytest.raises(InputError, match=r"preset\.json.*hps_1000w_reflector\.ies.*'luminous_flux_lm'"):
        lamp_preset("hps_1000w_reflector", library)


def test_bad_daylight_field_names_file_and_field(library):
    _edit(library, _scale("luminous_efficacy_lm_w", 1.02), name="cie_d65")
    with pytest.raises(InputError, match=r"cie_d65/preset\.json'?: field 'luminous_efficacy_lm_w'"):
        lamp_preset("cie_d65", library)


def test_edited_file_is_read_again(library):
    first = lamp_preset("hps_1000w_reflector", library)
    _edit(library, lambda d: d.update(description="another reflector"))
    os.utime(library / "hps_1000w_reflector" / "preset.json", ns=(1, 1))  # a new stamp whatever the clock
    again = lamp_preset("hps_1000w_reflector", library)
    assert again is not first and again.description == "another reflector"
