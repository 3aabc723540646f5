"""Photon paths of any length on a device with a loop limit: photons suspended and resumed.

llvmpipe before Mesa 25 ends a shader invocation's loops after 65 535 iterations in all (BVH
steps, leaf tests, channel loops and bounces together: tests/gpu/test_extremes.py), so a photon
whose path needs more simply stops, and the batch's ledger check refuses the trace. There, an
invocation traces at most :func:`segment_budget` segments of its photon; a photon still going
then writes its state (origin, direction, depth, the triangle and instance it left, its bucket,
its random-number stream and its power per channel) to the resume buffer and the invocation
ends. The next pass of the same dispatch resumes those photons where they stopped, until none is
left. A photon's random numbers continue its own stream, and tallies are integer sums, so the
answer is the same to the bit as on a device without the limit (tests/gpu/test_photon_resume.py).

Resume buffer (binding RESUME, uint words): word 0 counts the photons suspended by the running
pass; two areas of ``capacity`` photon records each follow from word :data:`HEADER_WORDS`, one
read and one written by each pass, swapped between passes. A record is :data:`STATE_WORDS`
words of state and two words (one uint64) per carried channel. ``GREENFLUX_RESUME_SEGMENTS=N``
forces a budget of N segments on any device (0: off), for tests and comparisons.
"""

from __future__ import annotations

import os

import numpy as np

from .mesa_runtime import has_loop_limit

RESUME_SEGMENTS_ENV = "GREENFLUX_RESUME_SEGMENTS"
HEADER_WORDS = 4               # the suspended count, padded to 16 bytes
STATE_WORDS = 16               # o (3), d (3), depth, skip_tri, skip_inst, channel, rng (4), direct flag, 1 spare
AREA_BYTES = 8 << 20           # each of the two record areas: at most 8 MiB (less for small traces)
LOOP_LIMIT = 65_535            # llvmpipe's per-invocation loop iterations (Mesa < 25)
# Loop iterations per segment, by the shader's structure: about 60 for the traversal of a scene
# like the paper's (32 node visits, 4 leaves), 3 channel loops per interaction, about 30 for the
# sensors' traversal. Half the limit is kept in reserve for scenes that need more per segment.
ITERATIONS_PER_SEGMENT = 60
ITERATIONS_PER_CHANNEL = 3
ITERATIONS_FOR_SENSORS = 30


def segment_budget(device: str, channels: int, full_spectrum: bool, sensors: bool) -> int:
    """Segments one invocation traces of its photon before suspending it, on ``device``; 0 where
    the device has no loop limit (nothing is suspended)."""
    asked = os.environ.get(RESUME_SEGMENTS_ENV, "").strip()
    if asked:
        if not asked.isdigit():
            raise ValueError(f"{RESUME_SEGMENTS_ENV}={asked!r}: give a number of segments (0: off)")
        return int(asked)
    if not has_loop_limit(device):
        return 0
    per_segment = ITERATIONS_PER_SEGMENT + ITERATIONS_PER_CHANNEL * (channels if full_spectrum else 1) \
        + (ITERATIONS_FOR_SENSORS if sensors else 0)
    return max(1, (LOOP_LIMIT // 2) // per_segment)


def record_words(channels: int, full_spectrum: bool) -> int:
    """uint words of one suspended photon's record."""
    return STATE_WORDS + 2 * (channels if full_spectrum else 1)


def capacity(channels: int, full_spectrum: bool, group: int, photons: int) -> int:
    """Photon records per area: the most photons one dispatch may trace (a multiple of ``group``),
    at most ``photons`` (the largest dispatch the trace can ask for) rounded up to the group."""
    fits = AREA_BYTES // (4 * record_words(channels, full_spectrum)) // group * group
    return max(group, min(fits, -(-photons // group) * group))


def resume_buffer(channels: int, full_spectrum: bool, records: int) -> np.ndarray:
    """The resume buffer's initial contents, two areas of ``records``: zeros (its count starts at 0)."""
    return np.zeros(HEADER_WORDS + 2 * records * record_words(channels, full_spectrum), dtype=np.uint32)
