"""A core TraceResult written into the .blend, and shown on the model in false colour.

Per-face figures become FACE-domain float attributes on the original meshes (names below,
including net CO₂ assimilation ``greenflux_assimilation`` from each polygon's absorbed YPF);
per-object spectra, the ledger, settings and timings go to ``scene.greenflux.result_json``; the
spectrum charts are packed images (bridge.charts). All are saved with the .blend. The export
triangulates Blender's polygons and tallies each polygon's triangles together (core face groups,
``ExportedObject.polygon_of_triangle``), so per-face results are per polygon.
Blender stores attributes as float32 (about 7 significant digits); the JSON keeps float64.

A trace split into light components (daylight: bridge.components) adds, per FACE object,
``greenflux_absorbed_<component>`` (W) and ``greenflux_ppfd_absorbed_<component>``
(µmol m⁻² s⁻¹) for "direct", "diffuse" and "lamps", and per object a "components" table in the
JSON; sensors get their readings as bridge.sensors describes.
"""

from __future__ import annotations

import json

import numpy as np

from ..core.plant.par import par_photon_flux_umol_s
from ..core.results.report_files import plant_entry
from .charts import remove_charts
from .daylight import DIFFUSE, DIRECT, LAMPS
from .sensors import SENSOR_PPFD, SENSOR_UNITS, sensor_entry, sensor_writes

ABSORBED = "greenflux_absorbed"
ABSORBED_STDERR = "greenflux_absorbed_stderr"
DENSITY = "greenflux_absorbed_density"
PPFD = "greenflux_ppfd_absorbed"
ASSIMILATION = "greenflux_assimilation"
FALSE_COLOUR = "greenflux_false_colour"
NO_VALUE_RGBA = (0.5, 0.5, 0.5, 1.0)  # false colour of a face without a value (NaN)
COMPONENTS = (DIRECT, DIFFUSE, LAMPS)
UNITS = {ABSORBED: "W", ABSORBED_STDERR: "W", DENSITY: "W/m²", PPFD: "µmol m⁻² s⁻¹", ASSIMILATION: "µmol CO₂ m⁻² s⁻¹",
         **{f"{ABSORBED}_{c}": "W" for c in COMPONENTS}, **{f"{PPFD}_{c}": "µmol m⁻² s⁻¹" for c in COMPONENTS},
         **SENSOR_UNITS, **{f"{SENSOR_PPFD}_{c}": "µmol m⁻² s⁻¹" for c in COMPONENTS}}
ATTRIBUTES = tuple(UNITS) + (FALSE_COLOUR,)


def polygon_figures(obj, result) -> dict:
    """Per-polygon figures (float64) of an exported FACE object: absorbed W, its error, W/m² and
    absorbed PPFD in µmol m⁻² s⁻¹ (PAR 400-700 nm photons, core.plant.par). The engine tallies each
    polygon's triangles together (the export's face groups), so the errors are the polygons' own.
    Zero-area polygons get 0 per area."""
    n = int(obj.polygon_count)
    area = np.asarray(obj.polygon_area_m2, dtype=np.float64)
    absorbed = np.zeros(n)
    rows = result.total(obj.name, per_face=True)
    absorbed[: len(rows)] = rows  # polygons after the last traced one (no triangles) absorb nothing
    stderr = np.zeros(n)
    stderr[: len(rows)] = result.total_stderr(obj.name, per_face=True)
    par = np.zeros(n)
    par[: len(rows)] = par_photon_flux_umol_s(result.grid, result.absorbed(obj.name, per_face=True))

    def per_area(x):
        return np.divide(x, area, out=np.zeros(n), where=area > 0.0)

    # Net CO₂ assimilation from each polygon's absorbed YPF per m² (core/plant/photosynthesis.py defaults).
    assimilation = np.full(n, np.nan)
    assimilation[: len(rows)] = result.assimilation_umol_co2_m2_s(obj.name, per_face=True)
    assimilation[area <= 0.0] = np.nan
    figures = {ABSORBED: absorbed, ABSORBED_STDERR: stderr, DENSITY: per_area(absorbed), PPFD: per_area(par),
               ASSIMILATION: assimilation}
    for component, part in result.components.items():
        split = polygon_figures(obj, part)
        figures[f"{ABSORBED}_{component}"], figures[f"{PPFD}_{component}"] = split[ABSORBED], split[PPFD]
    return figures


def _absorbed_entry(result, name) -> dict:
    spectrum = result.absorbed(name)
    return {"absorbed_w": result.total(name), "absorbed_stderr_w": result.total_stderr(name),
            "absorbed_par_umol_s": float(par_photon_flux_umol_s(result.grid, spectrum)), **plant_entry(result, name)}


def light_summary(exp, result) -> dict:
    """The sensors' readings and the light components of a trace, JSON-ready (bpy-free):
    ``{"sensors": {name: entry}, "components": {name: {"lamps", "emitted_w"}}}``, each only when
    the trace has some."""
    summary = {}
    if exp.sensors:
        summary["sensors"] = {s.name: sensor_entry(s, result) for s in exp.sensors}
    if result.components:
        summary["components"] = {c: {"lamps": list((exp.components or {}).get(c, ())),
                                     "emitted_w": float(part.ledger["emitted"])}
                                 for c, part in result.components.items()}
    return summary


def result_document(exp, result, warnings=()) -> dict:
    """The JSON-ready figures of a trace (bpy-free): objects measured FACE or OBJECT, spectra in W
    per bucket with 1-sigma errors, the energy ledger, settings, device and timings."""
    objects = {}
    for obj in exp.objects:
        if obj.measure == "NONE":
            continue
        objects[obj.name] = {
            **_absorbed_entry(result, obj.name),
            "spectrum_w": result.absorbed(obj.name).tolist(), "spectrum_stderr_w": result.stderr(obj.name).tolist(),
            "object_name": obj.object_name, "is_instance": bool(obj.is_instance), "measure": obj.measure}
        if result.components:
            objects[obj.name]["components"] = {c: _absorbed_entry(part, obj.name)
                                               for c, part in result.components.items()}
    s, grid = result.settings, result.grid
    return {**light_summary(exp, result),
        "objects": objects, "wavelengths_nm": grid.centres_nm.tolist(), "bucket_edges_nm": grid.edges_nm.tolist(),
        "ledger": dict(result.ledger), "ledger_stderr": dict(result.ledger_stderr),
        "settings": {"photons": s.photons, "max_depth": s.max_depth, "seed": s.seed,
                     "wavelengths_nm": [grid.start_nm, grid.end_nm, grid.width_nm], "min_power": s.min_power,
                     "roulette": s.roulette, "spectral": s.spectral, "spectral_used": result.spectral_strategy,
                     "batches": s.batches},
        "photons": result.photons, "partial": result.partial, "device": result.device,
        "target_met": result.target_met, "rel_error": _finite_or_none(result.rel_error),
        "stop_reason": result.stop_reason,
        "timings": {k: float(v) for k, v in result.timings.items()},
        "memory": {k: int(v) for k, v in result.memory.items()}, "warnings": list(warnings)}


def _finite_or_none(x):
    return None if x is None or not np.isfinite(x) else float(x)


def _set_face_floats(mesh, name, values):
    attr = mesh.attributes.get(name)
    if attr is not None and (attr.domain != "FACE" or attr.data_type != "FLOAT"):
        mesh.attributes.remove(attr)
        attr = None
    if attr is None:
        attr = mesh.attributes.new(name, "FLOAT", "FACE")
    attr.data.foreach_set("value", np.ascontiguousarray(values, dtype=np.float32))


def write_results(bl_scene, exp, result) -> dict:
    """Replace the scene's GreenFlux results with ``result`` of the export ``exp``; return the
    document stored in ``bl_scene.greenflux.result_json`` (its "warnings" name every FACE object
    whose per-face figures could not be written to its mesh)."""
    import bpy

    warnings = []
    figures = []  # (mesh, figures), all computed before the .blend is touched
    written = set()
    for obj in exp.objects:
        if obj.measure != "FACE":
            continue
        bl_object = bpy.data.objects.get(obj.object_name) if obj.writable else None
        mesh = getattr(bl_object, "data", None)
        if not obj.writable or not isinstance(mesh, bpy.types.Mesh):
            why = "it is an instance" if obj.is_instance else "its evaluated mesh differs from the original (modifiers)"
            warnings.append(f"{obj.name!r}: per-face results not written to the mesh ({why}); totals are in the result")
        elif len(mesh.polygons) != obj.polygon_count:
            warnings.append(f"{obj.name!r}: per-face results not written: mesh {mesh.name!r} has "
                            f"{len(mesh.polygons)} faces, the traced one {obj.polygon_count}")
        elif mesh.name_full in written:
            warnings.append(f"{obj.name!r}: per-face results not written: its mesh {mesh.name!r} is shared "
                            "with another measured object")
        else:
            written.add(mesh.name_full)
            figures.append((mesh, polygon_figures(obj, result)))
    figures += sensor_writes(exp, result, warnings, _original_mesh)
    document = result_document(exp, result, list(exp.warnings) + warnings)
    text = json.dumps(document)
    clear_results(bl_scene)
    for mesh, values in figures:
        for name, array in values.items():
            _set_face_floats(mesh, name, array)
        mesh.update()
    bl_scene.greenflux.result_json = text
    bl_scene.greenflux.result_partial = result.partial
    return document


def _original_mesh(object_name):
    import bpy

    mesh = getattr(bpy.data.objects.get(object_name), "data", None)
    return mesh if isinstance(mesh, bpy.types.Mesh) else None


def load_document(bl_scene) -> dict | None:
    """The stored result document of the scene, or None before the first trace."""
    text = bl_scene.greenflux.result_json
    return json.loads(text) if text else None


def _result_object_names(bl_scene):
    """Names of the scene's objects and of the objects the stored result names."""
    names = {o.name for o in bl_scene.objects}
    document = load_document(bl_scene) or {}
    for table in ("objects", "sensors"):
        names.update(entry.get("object_name", "") for entry in document.get(table, {}).values())
    return names


def _result_meshes(bl_scene):
    """Meshes of the scene's objects and of the objects the stored result names."""
    import bpy

    meshes = {}
    for name in _result_object_names(bl_scene):
        obj = bpy.data.objects.get(name)
        if obj is not None and isinstance(obj.data, bpy.types.Mesh):
            meshes[obj.data.name_full] = obj.data
    return list(meshes.values())


def traced_meshes(bl_scene, attribute_name=ABSORBED):
    return [m for m in _result_meshes(bl_scene) if m.attributes.get(attribute_name) is not None]


def clear_results(bl_scene):
    """Remove GreenFlux attributes from the scene's meshes, the objects' chart images and the
    stored result."""
    remove_charts(_result_object_names(bl_scene))
    for mesh in _result_meshes(bl_scene):
        for name in ATTRIBUTES:
            attr = mesh.attributes.get(name)
            if attr is not None:
                mesh.attributes.remove(attr)
    bl_scene.greenflux.result_json = ""
    bl_scene.greenflux.result_partial = False


def store_legend(bl_scene, attribute_name, lo, hi, units):
    """Keep the false-colour range shown (for the results panel's legend) in the stored result."""
    document = load_document(bl_scene)
    if document is not None:
        document["legend"] = {"attribute": attribute_name, "lo": lo, "hi": hi, "units": units,
                              "colormap": "viridis"}
        bl_scene.greenflux.result_json = json.dumps(document)


def _face_values(mesh, attribute_name):
    attr = mesh.attributes.get(attribute_name)
    if attr is None or attr.domain != "FACE" or attr.data_type != "FLOAT":
        raise KeyError(f"mesh {mesh.name!r} has no GreenFlux face attribute {attribute_name!r}: trace it first")
    values = np.empty(len(attr.data), dtype=np.float32)
    attr.data.foreach_get("value", values)
    return values


def false_colour(bl_scene, mesh, attribute_name):
    """Colour ``mesh`` by a face attribute through the viridis map (perceptually uniform; matplotlib's
    table) and make that colour its active colour attribute. The range is the attribute's over every
    traced mesh of ``bl_scene`` (one legend for all); returns (lo, hi, units).

    The colours go on the CORNER domain: Blender's viewport shows only point and corner colours."""
    import matplotlib

    lo, hi = np.inf, -np.inf
    for other in traced_meshes(bl_scene, attribute_name) + [mesh]:
        v = _face_values(other, attribute_name)
        v = v[np.isfinite(v)]  # R:FR is NaN where no light came
        if len(v):
            lo, hi = min(lo, float(v.min())), max(hi, float(v.max()))
    if not np.isfinite(lo):
        lo = hi = 0.0
    values = _face_values(mesh, attribute_name).astype(np.float64)
    t = np.clip((values - lo) / (hi - lo), 0.0, 1.0) if hi > lo else np.zeros_like(values)
    rgba = matplotlib.colormaps["viridis"](np.nan_to_num(t)).astype(np.float32)  # sRGB-encoded
    rgba[~np.isfinite(values)] = NO_VALUE_RGBA
    loop_total = np.empty(len(mesh.polygons), dtype=np.int32)
    mesh.polygons.foreach_get("loop_total", loop_total)
    old = mesh.attributes.get(FALSE_COLOUR)
    if old is not None:
        mesh.attributes.remove(old)
    colour = mesh.color_attributes.new(FALSE_COLOUR, "BYTE_COLOR", "CORNER")
    colour.data.foreach_set("color_srgb", np.repeat(rgba, loop_total, axis=0).ravel())
    mesh.color_attributes.active_color = colour
    mesh.update()
    return lo, hi, UNITS.get(attribute_name, "")
