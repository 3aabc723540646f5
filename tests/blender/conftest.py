"""Tests that run real Blender through the PyPI bpy module, headless: the property groups,
operators and panels, the command line's ``run``, and the built extension installed from its zip."""
