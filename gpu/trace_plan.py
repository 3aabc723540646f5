"""What a trace is before anything runs: the scene checked and packed, the buffers by binding, the
tally layout, the shader's features and the batches (GPU-free).

A :class:`TracePlan` is what both halves of a trace share: the accumulator (gpu/accumulator.py)
reads tallies by its layout and sizes the memory by it; the batch tracer (gpu/batch_tracer.py)
compiles its features and uploads its buffers. Binding points, record strides, lamp kinds and
ledger slots are gpu/contract.py's.
"""

from __future__ import annotations

import itertools

import numpy as np

from ..core.errors import InputError
from ..core.geometry.scene import Scene
from ..core.results.result_plant import plant_weights
from ..core.settings import TraceSettings
from . import estimate, photon_resume, sensor_direct
from .contract import BINDING, RECORD_VEC4S, lamp_features, lamp_kind, ledger_slots
from .instancing import PackedInstancedGeometry
from .packing import PackedGeometry, PackedSensors, SpectralTables, wide_depth

WORKGROUP_SIZE = 64
LAMP_VEC4S = RECORD_VEC4S.LAMP  # vec4 per lamp record (shaders/lamps.glsl)


class TracePlan:
    """A trace of ``scene`` with ``settings``, planned: the scene checked (InputError naming what
    is wrong, the stopping figure included), packed (``geometry``, ``sensors``, ``spectra``), the
    input arrays by binding (``inputs``, as uploaded), the uint64 tally slots by binding
    (``tally_sizes``), the shader's ``features`` and each batch's photons and first global photon
    index. ``count_traversal`` adds the BVH work counters (a benchmark diagnostic)."""

    def __init__(self, scene: Scene, settings: TraceSettings, *, count_traversal: bool = False):
        scene.check_traceable()
        self.scene, self.settings = scene, settings
        # Result rows: measured objects in scene order (blockers share one row after them).
        self.object_index = {m.name: i for i, m in enumerate(m for m in scene.tallied_objects if m.measured)}
        _check_target(scene, settings, self.object_index)
        self.geometry = geometry = PackedInstancedGeometry(scene) if scene.instances else PackedGeometry(scene)
        self.sensors = PackedSensors(scene, geometry.origin) if scene.sensors else None
        self.spectra = spectra = SpectralTables(scene, settings.wavelengths, settings.spectral, geometry.bounds,
                                                geometry.materials)
        # Sensors' direct light by shadow rays (gpu/sensor_direct.py), where there are sensors.
        self.sensor_direct_rays = self.sensors is not None and settings.sensor_direct == "shadow_rays"
        self.batch_sizes = settings.batch_sizes()
        # Each batch's first global photon index: a batch traces the same photons in any process.
        self.first_photon = list(itertools.accumulate(self.batch_sizes[:-1], initial=0))
        self.features = _defines(scene, geometry, spectra, settings, self.sensors)
        if self.sensor_direct_rays:  # points per sensor triangle, lamp and batch (gpu/sensor_direct.py)
            points = settings.sensor_points or sensor_direct.auto_points(
                max(self.batch_sizes), self.sensors.triangle_count, len(scene.lamps))
            self.features["SENSOR_POINTS"] = points
        nc, nobj = spectra.n_channels, len(geometry.object_names)
        self.tally_sizes = {BINDING.OBJECT_TALLY: nobj * nc, BINDING.FACE_TALLY: max(1, geometry.face_count * nc),
                            BINDING.LEDGER_TALLY: ledger_slots(nc, len(scene.lamps))}
        if self.sensors is not None:
            self.tally_sizes[BINDING.SENSOR_TALLY] = self.sensors.cell_count * nc
        if count_traversal:  # node visits and triangle tests
            self.features["COUNT_TRAVERSAL"] = 1
            self.tally_sizes[BINDING.TRAVERSAL_TALLY] = 2
        self.plant_weights = plant_weights(settings.wavelengths)
        self.inputs = self._packed_inputs()
        self.resume_capacity = self.resume_record_words = 0  # suspend_photons_for sets them

    def suspend_photons_for(self, device: str):
        """On a ``device`` with a loop limit (or with ``GREENFLUX_RESUME_SEGMENTS`` set), suspend
        each photon after a budget of segments per invocation and resume it in the next pass
        (gpu/photon_resume.py): the feature, its record layout and the resume buffer."""
        full = self.spectra.strategy == "full"
        segments = photon_resume.segment_budget(device, self.spectra.n_channels, full, self.sensors is not None)
        if segments <= 0:
            return
        self.features.update(RESUME_SEGMENTS=segments, RESUME_STATE_WORDS=photon_resume.STATE_WORDS)
        largest = min(max(self.batch_sizes), self.settings.dispatch_photons)  # the largest dispatch asked for
        self.resume_capacity = photon_resume.capacity(self.spectra.n_channels, full, WORKGROUP_SIZE, largest)
        self.resume_record_words = photon_resume.record_words(self.spectra.n_channels, full)
        self.inputs[BINDING.RESUME] = photon_resume.resume_buffer(self.spectra.n_channels, full, self.resume_capacity)

    def _packed_inputs(self) -> dict[int, np.ndarray]:
        """The input buffers' contents by binding (shaders/trace.comp), as uploaded."""
        scene, geometry, spectra = self.scene, self.geometry, self.spectra
        lamps, table_data = _pack_lamps(scene, geometry.bounds, geometry.origin, spectra.lamp_group)
        inputs = {
            BINDING.BVH_NODES: geometry.nodes, BINDING.TRIANGLES: geometry.triangles,
            BINDING.TRI_INFO: np.asarray(geometry.tri_info, dtype=np.uint32),
            BINDING.TRI_MATERIAL: geometry.tri_material,
            BINDING.LAMPS: lamps, BINDING.LAMP_CDF: spectra.lamp_cdf, BINDING.OPTICS: spectra.optics_buffer,
            BINDING.DIRECTION_TABLES: table_data,
        }
        if self.sensors is not None:
            inputs[BINDING.SENSOR_GEOMETRY] = self.sensors.data
        if self.sensor_direct_rays:
            inputs[BINDING.DIRECT_LIGHT] = sensor_direct.direct_light_buffer(scene, geometry.bounds, spectra)
        if scene.instances:
            inputs[BINDING.INSTANCES] = geometry.instances
        if spectra.strategy == "full":
            inputs[BINDING.SPECTRAL_TABLE] = spectra.lamp_units
        elif spectra.strategy == "sampled":
            inputs[BINDING.SPECTRAL_TABLE] = spectra.channel_cdf
        return {b: np.ascontiguousarray(a) for b, a in inputs.items()}

    def layout(self) -> estimate.TraceLayout:
        """The sizes this trace's memory follows (gpu/estimate.py)."""
        sensors, geometry, scene = self.sensors, self.geometry, self.scene
        return estimate.TraceLayout(
            object_rows=len(geometry.object_names), face_rows=geometry.face_count,
            cell_rows=sensors.cell_count if sensors is not None else 0, sensors=len(scene.sensors),
            grid=self.settings.wavelengths, channels=self.spectra.n_channels,
            channel_per_bucket=self.spectra.strategy != "grey", plant_figures=self.plant_weights.shape[1],
            tally_slots=dict(self.tally_sizes), input_bytes={b: a.nbytes for b, a in self.inputs.items()},
            triangles=geometry.triangle_count,
            per_face=tuple((m.face_result_count, m.name) for m in [*scene.meshes, *scene.instances] if m.per_face))


def _pack_lamps(scene: Scene, bounds, origin, groups) -> tuple[np.ndarray, np.ndarray]:
    """Lamp records, and the direction tables of photometric lamps and skies concatenated."""
    out = np.zeros((len(scene.lamps), LAMP_VEC4S, 4), dtype=np.float32)
    tables, offset = [], 0
    for i, lamp in enumerate(scene.lamps):
        kind, position, axis, u, v, (a, b) = lamp.emitter(bounds)
        out[i, 0, :3], out[i, 0, 3] = np.asarray(position) - origin, lamp_kind(kind).id
        out[i, 1, :3], out[i, 1, 3] = axis, a
        out[i, 2, :3], out[i, 2, 3] = u, b
        out[i, 3, :3] = v
        header = [groups[i], 0, 0, 0]
        table = lamp.direction_table(bounds)
        if table is not None:
            data = table.packed()
            header = [groups[i], offset, *table.shape]
            tables.append(data)
            offset += len(data)
        out[i, 3, 3] = np.array([header[0]], dtype=np.int32).view(np.float32)[0]
        out[i, 4, :3] = np.array(header[1:], dtype=np.int32).view(np.float32)
        out[i, 5, :3] = lamp.half_extents(bounds)
    table_data = np.concatenate(tables) if tables else np.zeros(1, dtype=np.float32)
    return out, table_data


def _defines(scene, geometry, spectra, settings, sensors=None) -> dict:
    """The ``#define``s the trace shader is compiled with for this scene and these settings."""
    kinds = {lamp.kind for lamp in scene.lamps}
    wide = geometry.bvh_width == 4  # flat scenes only: instanced ones stay binary
    soft = any(getattr(lamp, "soft_edge", 0.0) > 0.0 for lamp in scene.lamps)
    return {
        "WORKGROUP_SIZE": WORKGROUP_SIZE,
        "N_CHANNELS": spectra.n_channels,
        "N_LAMPS": len(scene.lamps),
        "SPECTRAL_FULL": spectra.strategy == "full",
        "SPECTRAL_SAMPLED": spectra.strategy == "sampled",
        "HAS_TRANSMISSION": spectra.has_transmission,
        "HAS_FACE_TALLY": geometry.face_count > 0,
        "USE_ROULETTE": settings.roulette > 0.0,
        "USE_MIN_POWER": settings.min_power > 0.0,
        "STRATIFIED": settings.stratified,
        **lamp_features(kinds),
        "HAS_SOFT_SPOT": soft,
        # a binary node pushes at most one child, a 4-wide one three (gpu/packing.py pack_wide_nodes)
        "WIDE_BVH": wide,
        "STACK_SIZE": max(8, 3 * wide_depth(geometry.bvh_depth) + 2 if wide else geometry.bvh_depth + 2),
        "HAS_INSTANCES": bool(scene.instances),
        **({"TOP_STACK_SIZE": max(8, geometry.top_depth + 2)} if scene.instances else {}),
        "HAS_SENSORS": bool(scene.sensors),
        "SENSOR_DIRECT_RAYS": sensors is not None and settings.sensor_direct == "shadow_rays",
        **{k: v for k, v in spectra.material_features.items() if k != "HAS_TRANSMISSION"},
    } | ({} if sensors is None else {"SENSOR_TRI_BASE": sensors.triangle_base,
                                     "SENSOR_STACK_SIZE": max(8, sensors.bvh_depth + 2)})


def _check_target(scene: Scene, settings: TraceSettings, object_index: dict):
    """A stopping figure must exist in the scene (InputError naming what is missing)."""
    target = settings.target
    if target == "faces95" and not any(m.per_face for m in scene.tallied_objects):
        raise InputError("target 'faces95' needs per-face tallies: no object is measured per face")
    if target == "sensors" and not scene.sensors:
        raise InputError("target 'sensors' needs sensors: the scene has none (scene.add_sensor)")
    if isinstance(target, tuple):
        missing = [name for name in target if name not in object_index]
        if missing:
            raise InputError(f"target: no object named {', '.join(map(repr, missing))} in the scene")
