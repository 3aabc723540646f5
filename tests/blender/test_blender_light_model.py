"""The light-model panel and TraceSettings in one table (bridge/light_model.py): every settings field
the panel holds is in it, the panel draws every property it names, a settings value written
through it reads back equal, and the trace presets set, through it, the properties the panel shows."""

import pytest

from test_blender_panels import context_for, draw, panels  # noqa: F401  (panels: the fixture)

import greenflux as gf
from greenflux.bridge.light_model import NOT_ON_PANEL, PANEL_FIELDS, settings_from_props, write_settings

# scene.greenflux properties of the panel that are not trace settings (what is traced, how shown).
NOT_SETTINGS = {"scope", "collection"}


def _drawn(blender, panels, **state):
    props = blender.context.scene.greenflux
    for name, value in state.items():
        setattr(props, name, value)
    return set(draw(blender, panels.light_model.GREENFLUX_PT_light_model, context_for(blender)).names(props))


def test_the_table_holds_every_settings_field_the_panel_draws(blender, panels):
    init = [f.name for f in gf.TraceSettings.__dataclass_fields__.values() if f.init]
    fields = [f.field for f in PANEL_FIELDS]
    assert sorted(fields) == sorted(set(init) - set(NOT_ON_PANEL)) and len(fields) == len(set(fields))
    in_table = {prop for f in PANEL_FIELDS for prop in f.props}
    drawn = set()
    for cutoff in ("MIN_POWER", "ROULETTE"):  # each cut-off shows its own threshold
        drawn |= _drawn(blender, panels, cutoff=cutoff, use_target_error=True)
    assert drawn - NOT_SETTINGS == in_table


@pytest.mark.parametrize("settings", [
    gf.TraceSettings(),
    gf.TraceSettings.make(photons=20_000, max_depth=7, seed=3, wavelengths=(400, 700, 12.5), roulette=0.05,
                          spectral="sampled", batches=8, stratified=False),
    gf.TraceSettings.make(photons=2**22, min_power=0.002, target_error=0.02, time_limit=30.0, spectral="full"),
    gf.TraceSettings.make(photons=50_000, sensor_direct="photons"),
    gf.TraceSettings.make(photons=50_000, sensor_points=8),
])
def test_settings_written_through_the_table_read_back_equal(blender, settings):
    props = blender.context.scene.greenflux
    write_settings(props, settings)
    assert settings_from_props(props) == settings
    write_settings(props, {"target_error": None, "time_limit": None, "roulette": 0.0, "min_power": 0.0})
    back = settings_from_props(props)
    assert not back.progressive and props.cutoff == "NONE" and not props.use_target_error
    assert (back.photons, back.max_depth, back.wavelengths) == (settings.photons, settings.max_depth,
                                                               settings.wavelengths)
    with pytest.raises(gf.InputError, match="no property"):
        write_settings(props, {"dispatch_photons": 1024})
    with pytest.raises(gf.InputError, match="max_depth"):  # checked first: nothing is set
        write_settings(props, {"photons": 5_000, "max_depth": 0})
    assert props.photons == settings.photons


@pytest.mark.parametrize("name", ("preview", "design", "final"))
def test_a_preset_sets_what_the_panel_reads_back(blender, panels, name):
    props = blender.context.scene.greenflux
    props.cutoff, props.photons = "ROULETTE", 5_000
    assert blender.ops.greenflux.apply_trace_preset(preset=name) == {"FINISHED"}
    preset = gf.trace_preset(name)
    assert props.use_target_error and props.cutoff == "NONE" and props.photons == 100_000_000
    assert props.spectral == preset["spectral"].upper() and props.max_depth == preset["max_depth"]
    drawn = _drawn(blender, panels)
    assert {"use_target_error", "target_error", "max_depth", "spectral", "wavelength_min_nm"} <= drawn
    assert panels.light_model.photons_label(props) == "Photons (max)"
    read = settings_from_props(props)
    assert read == gf.TraceSettings.make(photons=100_000_000, **preset)


def test_photons_above_2_to_the_31_are_held_in_thousands_or_millions(blender):
    """Blender's IntProperty is 32-bit: 10^10 photons are 10 000 million on the panel, read back
    exactly; a count that is no whole number of thousands above 2^31 is refused, naming photons,
    with nothing set; the CLI's --photons takes it too."""
    from greenflux.bridge.light_model import panel_photons
    props = blender.context.scene.greenflux
    write_settings(props, {"photons": 10**10})
    assert (props.photons, props.photons_unit) == (10_000, "MILLION")
    assert settings_from_props(props).photons == 10**10 == panel_photons(props)
    write_settings(props, {"photons": 3_000_001_000})
    assert (props.photons, props.photons_unit) == (3_000_001, "THOUSAND")
    write_settings(props, {"photons": 20_000})
    assert (props.photons, props.photons_unit) == (20_000, "ONE")
    with pytest.raises(gf.InputError, match="photons: 3000000001 cannot be held"):
        write_settings(props, {"photons": 3_000_000_001, "seed": 77})
    assert props.seed != 77 and panel_photons(props) == 20_000
    props.photons, props.photons_unit = 5, "MILLION"  # typed by a user
    assert settings_from_props(props).photons == 5_000_000


def test_cli_photons_above_2_to_the_31(blender, tmp_path):
    from greenflux.apps.batch import BatchInputError, _override_photons
    props = blender.context.scene.greenflux
    _override_photons(props, 4_000_000_000)
    assert settings_from_props(props).photons == 4 * 10**9
    with pytest.raises(BatchInputError, match="--photons 10: must be at least 1000"):
        _override_photons(props, 10)
