"""The leaf library: every preset loads and gives sensible optics; bad files are named."""

import json
import os
import shutil

import numpy as np
import pytest

from greenflux.core.errors import InputError
from greenflux.core.optics.leaf_presets import LEAF_PRESETS_DIR, leaf_preset, leaf_presets
from greenflux.core.spectra.spectrum import SpectralGrid

EXPECTED = {"tomato", "cucumber", "lettuce", "rose", "soybean", "generic_c3", "shade_leaf"}


def test_library_has_the_expected_leaves():
    assert EXPECTED <= set(leaf_presets())


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_preset_loads_with_provenance(name):
    preset = leaf_preset(name)
    assert preset.name == name and preset.description
    doc = json.loads((LEAF_PRESETS_DIR / f"{name}.json").read_text(encoding="utf-8"))
    assert preset.parameters.as_dict() == pytest.approx(doc["parameters"])
    assert set(preset.provenance) == set(doc["parameters"])
    assert all(note.strip() for note in preset.provenance.values())
    assert preset.references and leaf_preset(name) is preset  # read once


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_preset_optics_are_physical_and_green(name):
    optics = leaf_preset(name).optics()
    assert np.max(optics.reflectance + optics.transmittance) <= 1.0 + 1e-12
    assert 0.8 <= optics.mean_absorptance() <= 0.95  # PAR, 400-700 nm
    w = optics.wavelengths
    # green: reflects more at 550 nm than in the red chlorophyll band
    assert optics.reflectance[w == 550] > 1.5 * optics.reflectance[w == 670]


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_preset_material_covers_the_default_grid(name):
    optics = leaf_preset(name).material().bucket_optics(SpectralGrid(300, 800, 5))
    assert np.all(optics > 0) and np.all(optics[:, 0] + optics[:, 1] <= 1)
    plain = leaf_preset(name).material("plain", extend_below_400_nm=False)
    assert plain.name == "plain" and plain.bucket_optics(SpectralGrid(300, 400, 5))[0, 0] == 0


def test_unknown_preset_lists_the_choices():
    with pytest.raises(InputError, match="tomato"):
        leaf_preset("banana")


@pytest.fixture
def library(tmp_path):
    """A copy of the tomato preset in its own folder, to break."""
    shutil.copy(LEAF_PRESETS_DIR / "tomato.json", tmp_path / "tomato.json")
    return tmp_path


def _edit(library, change):
    path = library / "tomato.json"
    doc = json.loads(path.read_text(encoding="utf-8"))
    change(doc)
    path.write_text(json.dumps(doc), encoding="utf-8")


def test_syntax_error_names_file_and_line(library):
    path = library / "tomato.json"
    path.write_text(path.read_text(encoding="utf-8").replace('"cab":', '"cab"'), encoding="utf-8")
    with pytest.raises(InputError, match=r"tomato\.json.*line \d+"):
        leaf_preset("tomato", library)


@pytest.mark.parametrize("change,field", [
    (lambda d: d["parameters"].update(cab=500.0), "parameters.cab"),
    (lambda d: d["parameters"].update(cw="wet"), "parameters.cw"),
    (lambda d: d["parameters"].pop("cm"), "parameters.cm"),
    (lambda d: d["parameters"].update(lai=3.0), "parameters.lai"),
    (lambda d: d["provenance"].update(cw=" "), "provenance.cw"),
    (lambda d: d["units"].update(cm="mg/cm2"), "units.cm"),
    (lambda d: d.pop("references"), "'references'"),
    (lambda d: d.update(references=[]), "'references'"),
    (lambda d: d.update(name="tomatoes"), "'name'"),
    (lambda d: d.update(colour="red"), "'colour'"),
])
def test_bad_field_names_file_and_field(library, change, field):
    _edit(library, change)
    with pytest.raises(InputError, match=r"tomato\.json") as info:
        leaf_preset("tomato", library)
    assert field in str(info.value)


def test_edited_file_is_read_again(library):
    first = leaf_preset("tomato", library)
    _edit(library, lambda d: d["parameters"].update(cab=20.0))
    os.utime(library / "tomato.json", ns=(1, 1))  # a different stamp whatever the clock
    assert leaf_preset("tomato", library).parameters.cab == 20.0 != first.parameters.cab
