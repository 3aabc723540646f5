"""Blender panels (bpy only here): Material, Light, Scene and Object properties tabs and the
3D viewport's results sidebar. One module per panel; each has its own ``classes`` tuple."""

from ..registry import register_classes, unregister_classes
from . import charts, light, light_model, material, measure, results

classes = (material.classes + light.classes + light_model.classes + measure.classes
           + results.classes)


def register():
    charts.register()
    register_classes(classes)


def unregister():
    unregister_classes(classes)
    charts.unregister()
