// Exact, order-independent tallies: 64-bit unsigned fixed-point sums built from 32-bit atomics
// (low word with carry into the high word). Integer addition commutes, so a given seed gives
// bit-identical sums whatever order the invocations run in. Power is counted in units of
// 2^-32 of one photon's initial power.

#ifndef N_CHANNELS
#define N_CHANNELS 1
#endif
#ifndef N_LAMPS
#define N_LAMPS 1
#endif

#ifndef GF_CONTRACT
#error the GPU contract (gpu/contract.py) is missing: assemble with gpu/shader_source.py
#endif
// Ledger: the categories LEDGER_<NAME> (gpu/contract.py), each N_CHANNELS slots; then one photon
// count per lamp; then ray segments. LEDGER_EMITTED is tallied only when a photon's bucket is sampled.
#define LEDGER_LAMP_COUNT (LEDGER_CATEGORIES * N_CHANNELS)
#define LEDGER_SEGMENTS (LEDGER_LAMP_COUNT + N_LAMPS)

layout(std430, binding = BINDING_OBJECT_TALLY) buffer ObjectTally { uint object_tally[]; };
layout(std430, binding = BINDING_FACE_TALLY) buffer FaceTally { uint face_tally[]; };
layout(std430, binding = BINDING_LEDGER_TALLY) buffer LedgerTally { uint ledger_tally[]; };
#if COUNT_TRAVERSAL  // node visits, triangle tests
layout(std430, binding = BINDING_TRAVERSAL_TALLY) buffer TraversalTally { uint traversal_tally[]; };
#endif

#define TALLY_ADD(buf, slot, value) {                                   \
    uint64_t v_ = (value);                                              \
    if (v_ != 0UL) {                                                    \
        uint lo_ = uint(v_), hi_ = uint(v_ >> 32u);                     \
        uint old_ = atomicAdd(buf[2u * uint(slot)], lo_);               \
        if (old_ + lo_ < old_) hi_ += 1u;                               \
        if (hi_ != 0u) atomicAdd(buf[2u * uint(slot) + 1u], hi_);       \
    }                                                                   \
}

#define LEDGER_ADD(category, channel, value) TALLY_ADD(ledger_tally, (category) * N_CHANNELS + int(channel), value)
