"""The GPU half of a trace: upload a plan's buffers, dispatch a batch, read its tallies back, release.

A :class:`BatchTracer` compiles the plan's shader variant (gpu/programs.py) and uploads its input
buffers and tally buffers on one GL context. :meth:`BatchTracer.trace_batch` traces any one batch
of the planned run and returns its raw integer tallies, which the accumulator adds
(gpu/accumulator.py); it keeps no statistics. Dispatches are sized by the pacer
(gpu/dispatch_pacing.py), which results never depend on.
"""

from __future__ import annotations

import time

import numpy as np

from . import estimate, sensor_direct
from .buffer_textures import geometry_reads, geometry_textures
from .contract import BINDING
from .dispatch_pacing import DispatchPacer
from .persistent_lanes import lane_groups
from .photon_resume import HEADER_WORDS
from .programs import program_for
from .trace_plan import WORKGROUP_SIZE, TracePlan


class BatchTracer:
    """``plan`` compiled and uploaded on ``ctx`` (``device`` names it in errors): ``compile_s``,
    ``gpu_bytes`` and ``memory`` (GPU bytes per component, by the estimate's own accounting)
    say what that took. :meth:`release` frees the buffers; the program stays cached on the
    context."""

    def __init__(self, plan: TracePlan, ctx, device: str = ""):
        self.plan, self.ctx, self.device = plan, ctx, device
        # With suspended photons (gpu/photon_resume.py) a dispatch holds at most what one record area holds.
        self.resume = plan.features.get("RESUME_SEGMENTS", 0) > 0
        limit = min(plan.settings.dispatch_photons, plan.resume_capacity) if self.resume else plan.settings.dispatch_photons
        self.pacer = DispatchPacer(limit, WORKGROUP_SIZE)
        self._buffers = []
        with ctx:  # another context (Blender's, OSMesa) may be current here
            self._upload()

    def _upload(self):
        plan, settings, ctx = self.plan, self.plan.settings, self.ctx
        # Read paths and dispatch shape first: a bad choice is refused before anything is allocated.
        reads, self.lane_groups = geometry_reads(), lane_groups(self.device)
        self._inputs = {b: ctx.buffer(a) for b, a in plan.inputs.items()}
        self._tallies = {b: ctx.buffer(reserve=8 * n) for b, n in plan.tally_sizes.items()}
        self._buffers = list(self._inputs.values()) + list(self._tallies.values())
        self.gpu_bytes = sum(b.size for b in self._buffers)
        # Nodes and triangles as buffer textures where this context can address them (the plan's
        # features then say so, and so does the result's).
        self._textures = geometry_textures(ctx, self._inputs, reads)
        plan.features["GEOMETRY_TEXTURES"] = self._textures is not None
        plan.features["PERSISTENT_LANES"] = self.lane_groups > 0  # gpu/persistent_lanes.py
        t_compile = time.perf_counter()
        try:
            # (the shadow rays' point count is not a feature of the photons' program)
            photon_features = {k: v for k, v in plan.features.items() if k != "SENSOR_POINTS"}
            self.program = program = program_for(ctx, "trace.comp", photon_features)
            # Sensors' direct light by shadow rays: a second program over the same buffers.
            self.direct = program_for(ctx, "sensor_direct.comp", plan.features) if plan.sensor_direct_rays else None
        except Exception:  # nothing stays allocated after a failed compile
            self.release()
            raise
        self._warm_up()
        self.compile_s = time.perf_counter() - t_compile
        # What was made, by the estimate's own accounting (tests compare the two).
        self.memory = estimate.gpu_memory({b: buf.size for b, buf in self._inputs.items()},
                                          {b: buf.size for b, buf in self._tallies.items()})
        program["u_max_depth"] = settings.max_depth
        program["u_ray_offset"] = plan.geometry.ray_offset_m
        if "u_optics_params_base" in program:
            program["u_optics_params_base"] = plan.spectra.optics_base
        for name, value in (("u_min_power", settings.min_power), ("u_roulette", settings.roulette)):
            if name in program:
                program[name] = value
        program["u_seed_lo"], program["u_seed_hi"] = settings.seed & 0xFFFFFFFF, settings.seed >> 32
        self.resume_passes = 0  # passes that resumed suspended photons (gpu/photon_resume.py)
        if self.resume:
            program["u_resume_pass"], program["u_resume_out"] = 0, HEADER_WORDS
        if self.direct is not None:
            direct = self.direct
            direct["u_seed_lo"], direct["u_seed_hi"] = settings.seed & 0xFFFFFFFF, settings.seed >> 32
            # used only where shadow rays may go through covers (else compiled out)
            for name, value in (("u_max_depth", settings.max_depth), ("u_ray_offset", plan.geometry.ray_offset_m),
                                ("u_optics_params_base", plan.spectra.optics_base)):
                if name in direct:
                    direct[name] = value
            self.direct_invocations = sensor_direct.invocations(plan.sensors.triangle_count,
                                                                plan.features["SENSOR_POINTS"], len(plan.scene.lamps))

    def _warm_up(self):
        """One empty dispatch (``u_photons`` = 0: every invocation returns at once) with the trace's
        buffers and textures bound, waited for. llvmpipe (and some GPU drivers) compile a program
        to machine code at its first dispatch, for the resources bound then: for a full-spectrum
        shader that takes seconds, which would otherwise count as the first batch's tracing time
        and make the speed measured there, the dispatch pacing and the projected run time
        (LongTraceWarning) wrong. Here it counts as compile time."""
        self._bind()
        self.program["u_photons"] = 0
        self.program.run(group_x=1)
        self.ctx.finish()

    def _resume_suspended(self, n: int):
        """Passes that resume the photons the dispatch just run suspended, until none is left
        (gpu/photon_resume.py). Each pass reads the area the last one wrote and writes the other."""
        plan, program, buffer = self.plan, self.program, self._inputs[BINDING.RESUME]
        areas = (HEADER_WORDS, HEADER_WORDS + plan.resume_capacity * plan.resume_record_words)
        written, passes = 0, 0
        while True:
            self.ctx.memory_barrier()
            suspended = int(np.frombuffer(buffer.read(size=4), dtype=np.uint32)[0])
            if suspended == 0:
                break
            if suspended > n:  # cannot happen: each photon of the pass writes at most one record
                raise RuntimeError(f"{suspended} photons suspended by a pass of {n} on {self.device}")
            buffer.write(b"\0\0\0\0")
            program["u_resume_pass"], program["u_photons"] = 1, suspended
            program["u_resume_in"], program["u_resume_out"] = areas[written], areas[1 - written]
            written, passes, n = 1 - written, passes + 1, suspended
            program.run(group_x=(suspended + WORKGROUP_SIZE - 1) // WORKGROUP_SIZE)
        program["u_resume_pass"], program["u_resume_out"] = 0, areas[0]
        self.resume_passes += passes

    def _add_direct_light(self, batch: int, batch_photons: int):
        """The sensors' direct light of batch ``batch`` by shadow rays (gpu/sensor_direct.py), added
        to its sensor tallies; its samples, like its photons, depend on the batch index only."""
        direct, total = self.direct, self.direct_invocations
        direct["u_batch_photons"] = batch_photons
        direct["u_scramble"] = _scramble_key(self.plan.settings.seed ^ 0x5AD0A5E7, batch)
        per_dispatch = 65_535 * WORKGROUP_SIZE  # GL's guaranteed workgroups per dimension
        self.ctx.memory_barrier()
        for start in range(0, total, per_dispatch):
            n = min(per_dispatch, total - start)
            first = batch * total + start
            direct["u_invocations"], direct["u_offset"] = n, start
            direct["u_first_lo"], direct["u_first_hi"] = first & 0xFFFFFFFF, first >> 32
            direct.run(group_x=(n + WORKGROUP_SIZE - 1) // WORKGROUP_SIZE)

    def _bind(self):
        for binding, buf in {**self._inputs, **self._tallies}.items():
            buf.bind_to_storage_buffer(binding)
        if self._textures is not None:
            self._textures.bind()

    @property
    def released(self) -> bool:
        return not self._buffers

    def trace_batch(self, batch: int, progress=None) -> dict[int, np.ndarray]:
        """Trace batch ``batch`` (0-based) of the planned run and return its raw tallies: the
        uint64 counts per tally binding (gpu/contract.py BINDING: objects, faces, ledger, sensor
        cells), before any conversion to watts. Any batch, in any order, in any process with the
        same scene and settings traces the same photons: its first global photon index and its
        Sobol' scramble key depend on the batch index only. ``progress(photons, seconds)`` is
        called after each timed dispatch with the batch's photons and seconds so far."""
        plan, settings, program = self.plan, self.plan.settings, self.program
        if not 0 <= batch < len(plan.batch_sizes):
            raise IndexError(f"batch {batch} is outside the run's {len(plan.batch_sizes)} batches")
        if self.released:
            raise RuntimeError("this trace's GPU buffers have been released")
        batch_photons = plan.batch_sizes[batch]
        with self.ctx:
            self._bind()
            for buf in self._tallies.values():
                buf.clear()
            if settings.stratified:  # a new Owen scramble of the Sobol' points per batch
                program["u_scramble"] = _scramble_key(settings.seed, batch)
            done, t_batch = 0, time.perf_counter()
            while done < batch_photons:
                n = self.pacer.next(batch_photons - done)
                start = plan.first_photon[batch] + done
                if settings.stratified:
                    program["u_batch_offset"] = done
                program["u_photons"] = n
                program["u_first_lo"], program["u_first_hi"] = start & 0xFFFFFFFF, start >> 32
                t_dispatch = time.perf_counter()
                groups = (n + WORKGROUP_SIZE - 1) // WORKGROUP_SIZE
                program.run(group_x=min(groups, self.lane_groups) if self.lane_groups else groups)
                if self.resume:
                    self._resume_suspended(n)
                if self.pacer.timing:  # to the dispatch's end: its time sizes the next (gpu/dispatch_pacing.py)
                    self.ctx.finish()
                    self.pacer.record(n, time.perf_counter() - t_dispatch)
                    if progress is not None:  # finished dispatches: the speed so far is real
                        progress(done + n, time.perf_counter() - t_batch)
                done += n
            if self.direct is not None:
                self._add_direct_light(batch, batch_photons)
            error = self.ctx.error
            if error != "GL_NO_ERROR":  # a failed dispatch traces nothing: never return its tallies
                raise RuntimeError(f"a dispatch of batch {batch} failed on {self.device}: {error}")
            return {b: _read_u64(self._tallies[b], n) for b, n in plan.tally_sizes.items()}

    def release(self):
        """Free the GPU buffers (the compiled program stays cached on the context)."""
        if self._buffers:
            with self.ctx:
                if self._textures is not None:
                    self._textures.release()
                for buf in self._buffers:
                    buf.release()
            self._buffers = []


def _read_u64(buffer, count: int) -> np.ndarray:
    words = np.frombuffer(buffer.read(size=8 * count), dtype=np.uint32).reshape(-1, 2)
    return words[:, 0].astype(np.uint64) | (words[:, 1].astype(np.uint64) << np.uint64(32))


def _scramble_key(seed: int, batch: int) -> tuple[int, int]:
    """Two 32-bit keys from (seed, batch) by SplitMix64 (Steele, Lea & Flood 2014)."""
    z = (seed * 0x9E3779B97F4A7C15 + batch * 0xD1B54A32D192ED03 + 0x632BE59BD9B4E019) % 2**64
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) % 2**64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) % 2**64
    z ^= z >> 31
    return z & 0xFFFFFFFF, z >> 32
