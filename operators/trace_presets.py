"""Apply a recommended trace preset (preview / design / final, core/trace_presets.py, derived from
the speed-accuracy study) to the scene's light-model settings, through the panel's table of
settings fields (bridge/light_model.py)."""

import bpy

from ..bridge.light_model import apply_preset

PRESET_ITEMS = (("preview", "Preview", "5 % answers fast: target 5 %, depth 3, 5 nm, sampled"),
                ("design", "Design", "Layout comparisons: target 1 %, depth 5, 5 nm, sampled"),
                ("final", "Final", "Reports and calibration: target 0.2 %, depth 20, 2 nm, sampled"))


class GREENFLUX_OT_apply_trace_preset(bpy.types.Operator):
    """Set the light model to a recommended preset (from the speed-accuracy study)"""

    bl_idname = "greenflux.apply_trace_preset"
    bl_label = "Apply Trace Preset"
    bl_options = {"REGISTER", "UNDO"}

    preset: bpy.props.EnumProperty(name="Preset", description="Light-model settings to apply: speed against accuracy",
                                   items=PRESET_ITEMS, default="design")

    @classmethod
    def poll(cls, context):
        if getattr(context.scene, "greenflux", None) is None:
            cls.poll_message_set("GreenFlux is not registered on this scene")
            return False
        return True

    def execute(self, context):
        apply_preset(context.scene.greenflux, self.preset)
        self.report({"INFO"}, f"GreenFlux light model set to the '{self.preset}' preset")
        return {"FINISHED"}


classes = (GREENFLUX_OT_apply_trace_preset,)
