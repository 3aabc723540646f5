"""Blender panels (bpy only here). The material, light, light-model and results panels arrive with
the Blender add-on work; until then this module registers no classes."""

from ..registry import register_classes, unregister_classes

classes = ()


def register():
    register_classes(classes)


def unregister():
    unregister_classes(classes)
