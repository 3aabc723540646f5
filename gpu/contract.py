"""The GPU contract: what the Python side and the shaders must agree on, declared once.

Five tables: the binding points of the shader storage buffers, the texture units of those also
read as buffer textures, the record strides (vec4s per
record of a packed buffer), the lamp kinds with the feature flag that compiles each one's
emission code, and the ledger categories in slot order. :func:`define_lines` turns them into
``#define``s that gpu/shader_source.py writes into every assembled shader (``BINDING_LAMPS 4``,
``LAMP_VEC4S 6``, ``LAMP_SPOT 1``, ``LEDGER_EMITTED 7``, ...); the GLSL files use only those names,
and tests/gpu/test_contract.py fails on a literal where a name belongs and on an entry nothing
uses. Adding a buffer is one entry in ``BINDING``; adding a lamp type is one entry in
``LAMP_KINDS``, its class in core/light/ (whose ``kind`` names the entry) and its branch in
shaders/lamps.glsl.

The same design as pbrt-v4's one list of light types serving CPU and GPU, here across two
languages: the numbers live in Python, the shaders see names.
"""

from __future__ import annotations

from dataclasses import dataclass


class Table(dict):
    """An ordered name → number table whose entries also read as attributes (``BINDING.LAMPS``);
    ``prefix`` and ``suffix`` form the shader names (``BINDING_LAMPS``)."""

    def __init__(self, prefix: str, entries: dict, suffix: str = ""):
        super().__init__(entries)
        self.prefix, self.suffix = prefix, suffix

    def __getattr__(self, name: str) -> int:
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None

    def shader_name(self, name: str) -> str:
        return f"{self.prefix}{name}{self.suffix}"

    def defines(self) -> dict:
        return {self.shader_name(name): value for name, value in self.items()}


# Shader storage buffers: layout(std430, binding = BINDING_<NAME>). The trace job uploads the inputs
# (packed by gpu/packing.py, gpu/instancing.py and the lamp packer) and reads the tallies back.
BINDING = Table("BINDING_", {
    "BVH_NODES": 0,          # shaders/bvh.glsl: scene BVH inner nodes (BVH_NODE_VEC4S each)
    "TRIANGLES": 1,          # shaders/bvh.glsl: v0, e1, e2 per triangle (TRIANGLE_VEC4S each)
    "TRI_INFO": 2,           # shaders/surface.glsl: (object slot, face slot) per triangle
    "TRI_MATERIAL": 3,       # shaders/surface.glsl: material index per triangle
    "LAMPS": 4,              # shaders/lamps.glsl: lamp records (LAMP_VEC4S each)
    "LAMP_CDF": 5,           # shaders/lamps.glsl: cumulative lamp selection probability
    "OPTICS": 6,             # shaders/surface.glsl: material records and parameters
    "OBJECT_TALLY": 7,       # shaders/tally.glsl: absorbed units per (object, channel)
    "FACE_TALLY": 8,         # shaders/tally.glsl: absorbed units per (face slot, channel)
    "LEDGER_TALLY": 9,       # shaders/tally.glsl: the energy ledger (see ledger_slots)
    "SPECTRAL_TABLE": 10,    # shaders/surface.glsl: lamp units (full) or channel CDF (sampled)
    "DIRECTION_TABLES": 11,  # shaders/direction_table.glsl: tabulated direction distributions
    "SENSOR_GEOMETRY": 12,   # shaders/sensors.glsl: sensor BVH nodes then triangles
    "SENSOR_TALLY": 13,      # shaders/sensors.glsl: incident units per (sensor cell, channel)
    "INSTANCES": 14,         # shaders/instances.glsl: instance records (INSTANCE_VEC4S each)
    "TRAVERSAL_TALLY": 15,   # shaders/tally.glsl: node visits, triangle tests (COUNT_TRAVERSAL)
    "RESUME": 16,            # shaders/trace.comp: suspended photons (RESUME_SEGMENTS, gpu/photon_resume.py)
    "DIRECT_LIGHT": 17,      # shaders/lamp_toward.glsl: lamps' normalisers and units (gpu/sensor_direct.py)
})

# Texture units of the storage buffers that are also read as buffer textures (samplerBuffer,
# texelFetch: cheaper than divergent SSBO reads on llvmpipe; gpu/buffer_textures.py). Each names
# the binding of the buffer it views: layout(binding = TEXTURE_UNIT_<NAME>) in shaders/bvh.glsl
# and shaders/sensors.glsl.
TEXTURE_UNIT = Table("TEXTURE_UNIT_", {
    "BVH_NODES": 0,          # RGBA32UI: the child codes' bits are NaN patterns as floats
    "TRIANGLES": 1,          # RGBA32F
    "SENSOR_GEOMETRY": 2,    # RGBA32UI: sensor nodes and triangles (cell slots as int bits)
})

# vec4s per record of a packed buffer: <NAME>_VEC4S.
RECORD_VEC4S = Table("", {
    "LAMP": 6,       # the lamp packer (_pack_lamps); layout in shaders/lamps.glsl
    "BVH_NODE": 4,   # gpu/packing.py pack_nodes: left box + code, right box + code
    "WIDE_BVH_NODE": 7,  # gpu/packing.py pack_wide_nodes: 4 slots' boxes component-wise, their codes
    "TRIANGLE": 3,   # gpu/packing.py: v0, e1, e2 (scene and sensor triangles)
    "INSTANCE": 8,   # gpu/instancing.py: inverse rows, forward rows, ints, sign
}, suffix="_VEC4S")


@dataclass(frozen=True)
class LampKind:
    """One emitter type: ``name`` is the ``kind`` its core lamp class declares, ``id`` the
    record's kind field (``LAMP_<NAME>`` in the shaders), ``flag`` the feature define that
    compiles its emission code in (on unless a trace's features turn it off)."""

    name: str
    id: int

    @property
    def shader_name(self) -> str:
        return f"LAMP_{self.name.upper()}"

    @property
    def flag(self) -> str:
        return f"HAS_{self.name.upper()}"


# Emitter types, by the ``kind`` of core/light (lamps.py, photometric_lamp.py, linear_lamp.py)
# and core/daylight/sky_lamp.py.
LAMP_KINDS = {k.name: k for k in (
    LampKind("point", 0), LampKind("spot", 1), LampKind("sun", 2), LampKind("rect", 3), LampKind("disc", 4),
    LampKind("photometric", 5), LampKind("sky", 6), LampKind("linear", 7),
)}

# Ledger categories, in slot order (shaders/tally.glsl): each N_CHANNELS slots; then one photon
# count per lamp; then the ray segments. EMITTED is tallied only when a photon's bucket is sampled.
LEDGER = Table("LEDGER_", {name: i for i, name in enumerate((
    "ESCAPED", "CUT_DEPTH", "CUT_POWER", "ROULETTE_LOST", "ROULETTE_GAIN", "REWEIGHT_LOST", "REWEIGHT_GAIN",
    "EMITTED"))})


def lamp_kind(name: str) -> LampKind:
    """The entry for a lamp's ``kind``; a kind missing here is a programming error, named."""
    try:
        return LAMP_KINDS[name]
    except KeyError:
        raise ValueError(f"lamp kind {name!r} is not in gpu/contract.py LAMP_KINDS "
                         f"({', '.join(LAMP_KINDS)})") from None


def lamp_features(kinds) -> dict:
    """Feature flags of a trace whose lamps have the ``kinds`` (names): only those compiled in."""
    kinds = {lamp_kind(k).name for k in kinds}
    return {kind.flag: kind.name in kinds for kind in LAMP_KINDS.values()}


def ledger_slots(n_channels: int, n_lamps: int) -> int:
    """Slots of the ledger tally: the categories per channel, a photon count per lamp, segments."""
    return len(LEDGER) * n_channels + n_lamps + 1


def contract_defines() -> dict:
    """Every name of the contract with its value, as the shaders see it."""
    return {
        **BINDING.defines(), **TEXTURE_UNIT.defines(), **RECORD_VEC4S.defines(),
        **{kind.shader_name: kind.id for kind in LAMP_KINDS.values()},
        **LEDGER.defines(), "LEDGER_CATEGORIES": len(LEDGER),
    }


def define_lines(features: dict | None = None) -> list[str]:
    """The contract block of an assembled shader: ``GF_CONTRACT`` (the pieces refuse to compile
    without it), the contract's names, and ``HAS_<KIND> 1`` for each lamp kind ``features`` does
    not set. A feature may not redefine a contract name."""
    features = features or {}
    values = contract_defines()
    clash = sorted(set(features) & set(values))
    if clash:
        raise ValueError(f"shader features {clash} would redefine GPU contract names (gpu/contract.py)")
    lines = ["#define GF_CONTRACT 1", *(f"#define {name} {value}" for name, value in values.items())]
    lines += [f"#define {k.flag} 1" for k in LAMP_KINDS.values() if k.flag not in features]
    return lines


def _check():
    ids = [k.id for k in LAMP_KINDS.values()]
    if sorted(ids) != list(range(len(ids))):
        raise AssertionError(f"gpu/contract.py: lamp kind ids must be 0..{len(ids) - 1}, got {ids}")
    if len(set(BINDING.values())) != len(BINDING):
        raise AssertionError("gpu/contract.py: two buffers share a binding point")
    if not set(TEXTURE_UNIT) <= set(BINDING) or len(set(TEXTURE_UNIT.values())) != len(TEXTURE_UNIT):
        raise AssertionError("gpu/contract.py: each texture unit views one buffer of BINDING, one unit each")


_check()
