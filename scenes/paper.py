"""The verification and benchmark scenes of the GPUFlux paper (Henke & Buck-Sorlin), section 2.4."""

from __future__ import annotations

import numpy as np

from ..core.light.lamps import SpotLamp
from ..core.optics.material import Material
from ..core.geometry.scene import Scene
from .primitives import box, grid_plane


def complex_scene(cubes: int = 2000, seed: int = 2017, reflectance: float = 0.5, per_face: bool = False) -> Scene:
    """The paper's complex scene (its Figure 11): ``cubes`` cubes of 10 cm at random in a 5 m box
    above a 5 × 5 m ground, one spot lamp 10 m above pointing down with a 30° full cone, 1000 W,
    every surface grey with ``reflectance``. Cubes are one object each, as GroIMP's boxes are."""
    rng = np.random.default_rng(seed)
    grey = Material("grey", reflectance=reflectance)
    scene = Scene()
    v, f = grid_plane(5.0, 5.0, 1, 1)
    scene.add_mesh("ground", v, f, grey, per_face=per_face)
    centres = rng.uniform([-2.45, -2.45, 0.05], [2.45, 2.45, 4.95], size=(cubes, 3))
    for i, c in enumerate(centres):
        v, f = box((0.1, 0.1, 0.1), centre=c)
        scene.add_mesh(f"cube{i:04d}", v, f, grey, per_face=per_face)
    scene.add_lamp(SpotLamp(position=(0.0, 0.0, 10.0), direction=(0.0, 0.0, -1.0), half_angle=15.0,
                            power=1000.0, name="spot"))
    return scene


def shader_test_scene(material: Material, power_w: float = 1000.0, spectrum=None) -> Scene:
    """The paper's shader test (its Figure 12): a test surface divides a closed black enclosure.

    A narrow spot below the surface points up at it; whatever the surface reflects is absorbed by
    the black lower half ("reflected"), whatever it transmits by the black upper half
    ("transmitted"). Square boxes replace the paper's cylinders: the fate of light is the same.
    """
    black = Material("black", reflectance=0.0)
    scene = Scene()
    v, f = grid_plane(1.0, 1.0, 1, 1, z_m=0.0)
    scene.add_mesh("shader", v, f, material)
    v, f = box((1.0, 1.0, 1.0), centre=(0.0, 0.0, -0.5), inward=True)
    top = np.all(v[f][:, :, 2] == 0.0, axis=1)
    scene.add_mesh("lower", v, f[~top], black)
    v, f = box((1.0, 1.0, 1.0), centre=(0.0, 0.0, 0.5), inward=True)
    bottom = np.all(v[f][:, :, 2] == 0.0, axis=1)
    scene.add_mesh("upper", v, f[~bottom], black)
    scene.add_lamp(SpotLamp(position=(0.0, 0.0, -0.9), direction=(0.0, 0.0, 1.0), half_angle=5.0,
                            power=power_w, spectrum=spectrum, name="spot"))
    return scene
