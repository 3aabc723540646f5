"""Menu labels of the preset libraries (core/preset_labels.py) from the presets' own metadata."""

from greenflux.core.light.lamp_presets import lamp_preset_labels, lamp_presets
from greenflux.core.optics.leaf_presets import leaf_preset_labels, leaf_presets
from greenflux.core.preset_labels import first_clause, lamp_label, leaf_label


def test_labels_come_from_the_descriptions():
    assert first_clause("Red/blue LED toplight (450 + 660 nm, 10 % blue photons): generic") == "Red/blue LED toplight"
    assert lamp_label({"name": "x", "kind": "luminaire", "description": "A lamp: generic", "efficacy_umol_j": 2.72}) \
        == "A lamp, 2.7 µmol/J"
    assert lamp_label({"name": "d65", "kind": "daylight", "description": "CIE D65 (average daylight), relative"}) \
        == "CIE D65, relative"
    assert lamp_label({"name": "bare", "kind": "luminaire", "description": ""}) == "bare"
    assert leaf_label({"name": "shade_leaf", "description": "Generic shade-grown (low-light) leaf: thin"}) \
        == "Generic shade-grown leaf"
    assert leaf_label({"name": "tomato", "species": "Solanum lycopersicum L."}) == "Tomato (Solanum lycopersicum L.)"


def test_every_shipped_preset_has_a_label_of_its_own():
    lamps, leaves = lamp_preset_labels(kind="luminaire"), leaf_preset_labels()
    assert list(lamps) == lamp_presets(kind="luminaire") and list(leaves) == leaf_presets()
    assert lamps["led_red_blue_toplight"][0] == "Red/blue LED toplight, 3.0 µmol/J"
    assert leaves["generic_c3"][0] == "Generic green C3 leaf"
    for labels in (lamps, leaves):
        names = [label for label, _ in labels.values()]
        assert len(set(names)) == len(names) and all("_" not in n for n in names), names
        assert all(description for _, description in labels.values())
