"""A trace run here, one batch at a time: the accumulator (gpu/accumulator.py) with a batch tracer
(gpu/batch_tracer.py) on this process's GL context.

:class:`TraceJob` is what the Blender operator, the command line and ``gf.trace`` drive (for a
trace split into light components, one per component: gpu/tracer.py): ``while not job.done:
job.run_batch()``, then ``job.result()``. Its :meth:`~TraceJob.merger` is the accumulator alone,
which needs no GL context: batches traced elsewhere are added to it (gpu/batch_range.py).
"""

from __future__ import annotations

import time

import numpy as np

from ..core.geometry.scene import Scene
from ..core.settings import TraceSettings
from . import estimate
from .accumulator import TraceAccumulator
from .batch_tracer import BatchTracer
from .context import describe, free_device_memory_bytes, get_context


class TraceJob(TraceAccumulator):
    """A trace prepared on the GPU and run one statistical batch at a time, so that a caller (the
    Blender operator, a progress bar) can report progress, show the current error and cancel.

    Validation, packing, the memory check (gpu/estimate.py) and compilation happen in the
    constructor: a job that exists can run. ``done`` turns true after the last planned batch, or
    for a target-accuracy run as soon as it has stopped (``stop_reason``: "target", "time_limit"
    or "photons"). :meth:`estimate` gives its memory and, once measured, its time. The
    statistics, progress and result are the accumulator's; ``tracer`` is the GPU half.
    """

    def __init__(self, scene: Scene, settings: TraceSettings, context=None, *, count_traversal=False,
                 long_trace_s=estimate.LONG_TRACE_S, host_memory_limit=None, gpu_memory_limit=None):
        super().__init__(scene, settings, count_traversal=count_traversal)
        self.long_trace_s = None if long_trace_s is None else float(long_trace_s)
        self.ctx = context or get_context()
        with self.ctx:  # make it current: another context (Blender's, OSMesa) may be current here
            self.device = describe(self.ctx)  # moderngl caches ctx.info on first read: read it while current
            gpu_free = gpu_memory_limit if gpu_memory_limit is not None else free_device_memory_bytes(self.ctx)
        # On a device with a loop limit, photons are suspended and resumed (gpu/photon_resume.py).
        self.plan.suspend_photons_for(self.device)
        estimate.check_memory(self.estimate(), self.device, host_limit=host_memory_limit, gpu_free=gpu_free,
                              gpu_source="the given gpu_memory_limit" if gpu_memory_limit is not None
                              else "reports", fits=estimate.what_fits(self.plan.layout(), self.device,
                                                                      host_memory_limit, gpu_free))
        self.tracer = BatchTracer(self.plan, self.ctx, self.device)
        self.compile_s, self.gpu_bytes, self.memory = self.tracer.compile_s, self.tracer.gpu_bytes, self.tracer.memory

    @classmethod
    def merger(cls, scene: Scene, settings: TraceSettings) -> TraceAccumulator:
        """The GPU-free half alone: it traces nothing and needs no GL context; it adds raw batch
        tallies traced elsewhere (:meth:`add_batch`, in batch order) and gives their
        :meth:`result`, the same bit for bit as the job that traced them all
        (gpu/batch_range.py). ``device``, ``compile_s``, ``trace_s`` and ``memory`` are for the
        caller to fill in from the tracing processes."""
        return TraceAccumulator(scene, settings)

    @property
    def pacer(self):
        """The dispatch pacer of the batch tracer (gpu/dispatch_pacing.py)."""
        return self.tracer.pacer

    @pacer.setter
    def pacer(self, pacer):
        self.tracer.pacer = pacer

    def run_batch(self):
        """Trace the next batch, read its tallies back and add them to the statistics; the speed
        measured on the way projects the run's time (:meth:`estimate`, LongTraceWarning)."""
        if self.done:
            raise RuntimeError("all batches of this trace have run")
        t0 = time.perf_counter()
        self.add_batch(self.tracer.trace_batch(self.batches_done, progress=self.note_speed))
        self.trace_s += time.perf_counter() - t0
        self.note_speed(0, 0.0)

    def trace_batch(self, batch: int) -> dict[int, np.ndarray]:
        """Batch ``batch``'s raw tallies (BatchTracer.trace_batch); nothing is added here."""
        return self.tracer.trace_batch(batch)

    def release(self):
        """Free the GPU buffers (the compiled program stays cached on the context)."""
        self.tracer.release()
