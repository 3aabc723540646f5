"""Object properties tab: what GreenFlux reports for the object (``object.greenflux``)."""

import bpy

from ..bridge import AUTO_FACE_BUDGET
from .base import PropertiesPanel, property_split
from .material import GEOMETRY_TYPES

MEASURE_NOTES = {
    "AUTO": "Per face up to 100 000 faces in all (instances per object)",
    "FACE": "Writes greenflux_absorbed, _absorbed_density, _ppfd_absorbed per face",
    "OBJECT": "Reports the object's absorbed total and spectrum",
    "NONE": "Still blocks and scatters light",
    "SENSOR": "Writes greenflux_ppfd, _ypf, _red_far_red, _irradiance per face; blocks nothing",
}


def draw_measure(layout, props):
    layout.prop(props, "measure", expand=True)
    if props.measure == "SENSOR":
        layout.prop(props, "sensor_two_sided")
    layout.label(text=MEASURE_NOTES[props.measure], icon="INFO")
    faces = len(getattr(props.id_data.data, "polygons", ()))
    if props.measure == "AUTO" and faces > AUTO_FACE_BUDGET:
        layout.label(text=f"{faces:,} faces: measured per object (set Per face to have them)", icon="ERROR")


class GREENFLUX_PT_object(PropertiesPanel, bpy.types.Panel):
    """Whether the object's absorbed light is reported per face, per object or not at all, or
    whether it is a sensor."""

    bl_idname = "GREENFLUX_PT_object"
    bl_label = "GreenFlux Measurement"
    bl_context = "object"
    context_member = "object"

    @classmethod
    def poll(cls, context):
        obj = getattr(context, "object", None)
        return obj is not None and obj.type in GEOMETRY_TYPES

    def draw(self, context):
        draw_measure(property_split(self.layout), self.settings(context))


classes = (GREENFLUX_PT_object,)
