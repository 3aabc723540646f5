"""Blender operators (bpy only here). The Trace operator arrives with the Blender add-on work;
until then this module registers no classes, so enabling the extension is harmless."""

from ..registry import register_classes, unregister_classes

classes = ()


def register():
    register_classes(classes)


def unregister():
    unregister_classes(classes)
