"""Light properties tab: the spectrum and output of ``light.greenflux``.

Which power GreenFlux uses is the one thing a lighting designer must never have to guess, so the
panel always shows the figure in use and says whether it overrides Blender's own Power.
"""

import bpy

from .base import PropertiesPanel, draw_problem, missing_file, property_split


def output_terms(light):
    """Blender's name for the light's output and GreenFlux's units for it: a sun's figures are
    per area normal to the beam (W/m², µmol m⁻² s⁻¹), every other light's are totals (W, µmol/s)."""
    if light.type == "SUN":
        return {"blender": "Strength", "radiant": "W/m²", "photon": "µmol m⁻² s⁻¹"}
    return {"blender": "Power", "radiant": "W", "photon": "µmol/s"}


def override_note(light):
    """The line saying that GreenFlux ignores Blender's own figure, and which figure that is."""
    terms = output_terms(light)
    return f"Overrides Blender's {terms['blender']} ({light.energy:g} {terms['radiant']})"


def output_in_use(props):
    """The output figure GreenFlux traces with, in the power mode's own units."""
    if props.power_mode == "RADIANT":
        return props.power_w
    if props.power_mode == "PHOTON":
        return props.photon_flux_umol_s
    return props.id_data.energy


def output_problem(props):
    """What is wrong with the light's settings in words, or None."""
    if props.spectrum_source == "FILE":
        if not props.spectrum_file:
            return "Choose a spectrum CSV file"
        problem = missing_file(props.spectrum_file)
        if problem:
            return problem
    if output_in_use(props) <= 0.0:
        return "Zero output: this light emits nothing"
    return None


def draw_spectrum(layout, props):
    layout.prop(props, "spectrum_source", expand=True)
    if props.spectrum_source == "PRESET":
        layout.prop(props, "spectrum_preset")
    else:
        layout.prop(props, "spectrum_file")


def draw_output(layout, props):
    light = props.id_data
    terms = output_terms(light)
    layout.prop(props, "power_mode")
    col = layout.column(align=True)
    if props.power_mode == "BLENDER":
        col.prop(light, "energy", text=f"Blender {terms['blender']} ({terms['radiant']})")
        col.label(text=f"Used as radiant {terms['radiant']}", icon="CHECKMARK")
    elif props.power_mode == "RADIANT":
        col.prop(props, "power_w", text=f"Radiant ({terms['radiant']})")
        col.label(text=override_note(light), icon="INFO")
    else:
        col.prop(props, "photon_flux_umol_s", text=f"Photon Flux ({terms['photon']})")
        col.label(text=override_note(light), icon="INFO")


class GREENFLUX_PT_light(PropertiesPanel, bpy.types.Panel):
    """Spectrum and output of the active light as GreenFlux traces it."""

    bl_idname = "GREENFLUX_PT_light"
    bl_label = "GreenFlux Lamp"
    bl_context = "data"

    @classmethod
    def settings(cls, context):
        obj = getattr(context, "object", None)
        return obj.data.greenflux if obj is not None and obj.type == "LIGHT" else None

    def draw(self, context):
        layout = property_split(self.layout)
        props = self.settings(context)
        draw_spectrum(layout, props)
        layout.separator()
        draw_output(layout, props)
        draw_problem(layout, output_problem(props))


classes = (GREENFLUX_PT_light,)
