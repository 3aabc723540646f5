"""Blender operators (bpy only here): Trace Light, Show Result on Model, Clear Results."""

from ..registry import register_classes, unregister_classes
from . import trace

classes = trace.classes


def register():
    register_classes(classes)


def unregister():
    unregister_classes(classes)
