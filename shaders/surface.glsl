// Surface interaction: Lambertian reflection and diffuse transmission with spectral R and T per
// side (front = side the triangle normal points to). Absorbed power 1 - R - T is deposited as an
// expected value; the photon continues with the rest. Power is integer, so what is deposited,
// carried on and cut always sums exactly to what was emitted.

layout(std430, binding = 2) readonly buffer TriInfo { uvec2 tri_info[]; };      // (object, face slot or ~0u)
layout(std430, binding = 3) readonly buffer TriMaterial { uint tri_material[]; };          // per triangle
// (material, channel, side): absorptance A, R/(R+T), T/(R+T), - (A formed in float64 on the host,
// so a tiny absorptance next to R ~ 1 survives float32; see gpu/packing.py shader_optics).
layout(std430, binding = 6) readonly buffer Optics { vec4 optics[]; };
#if SPECTRAL_FULL
layout(std430, binding = 10) readonly buffer LampUnits { uint64_t lamp_units[]; };  // (lamp, channel) initial power
#endif
#if SPECTRAL_SAMPLED
layout(std430, binding = 10) readonly buffer ChannelCdf { float channel_cdf[]; };  // (lamp, channel) cumulative
uint pick_channel(uint lamp, float u) {
    uint lo = uint(N_CHANNELS) * lamp, hi = lo + uint(N_CHANNELS) - 1u;
    while (lo < hi) {
        uint mid = (lo + hi) >> 1u;
        if (channel_cdf[mid] > u) hi = mid; else lo = mid + 1u;
    }
    return lo - uint(N_CHANNELS) * lamp;
}
#endif

void deposit(uvec2 info, uint channel, uint64_t absorbed) {
    TALLY_ADD(object_tally, info.x * uint(N_CHANNELS) + channel, absorbed);
#if HAS_FACE_TALLY
    if (info.y != 0xFFFFFFFFu) TALLY_ADD(face_tally, info.y * uint(N_CHANNELS) + channel, absorbed);
#endif
}

vec3 side_optics(uint material, uint channel, bool front) {
    return optics[2u * (material * uint(N_CHANNELS) + channel) + (front ? 0u : 1u)].xyz;
}

// One channel: absorb, then reflect with probability R/(R+T), else transmit. False: photon gone.
bool interact_single(inout uint64_t power, uint channel, uint material, bool front, uvec2 info,
                     inout Rng rng, out bool reflect_) {
    vec3 ars = side_optics(material, channel, front);
    uint64_t absorbed = portion(power, ars.x, rng);
    deposit(info, channel, absorbed);
    power -= absorbed;
    reflect_ = true;
#if HAS_TRANSMISSION
    reflect_ = rng_float(rng) < ars.y;
#endif
    return power != 0UL;
}

#if SPECTRAL_FULL
// All channels: absorb per channel; choose reflection with probability p (the reflected share of
// the remaining power, kept within [0.05, 0.95] when both happen) and reweight each channel by
// (R/(R+T))/p or (T/(R+T))/(1-p). The reweighting is unbiased; its gains and losses go to the ledger.
bool interact_full(inout uint64_t power[N_CHANNELS], uint material, bool front, uvec2 info,
                   inout Rng rng, out bool reflect_) {
    float reflected = 0.0, transmitted = 0.0;
    for (int c = 0; c < N_CHANNELS; ++c) {
        vec3 ars = side_optics(material, uint(c), front);
        uint64_t absorbed = portion(power[c], ars.x, rng);
        deposit(info, uint(c), absorbed);
        power[c] -= absorbed;
        reflected += float(power[c]) * ars.y;
        transmitted += float(power[c]) * ars.z;
    }
    reflect_ = true;
    if (reflected + transmitted <= 0.0) {  // nothing scatters: whatever rounding left is absorbed too
        for (int c = 0; c < N_CHANNELS; ++c) { deposit(info, uint(c), power[c]); power[c] = 0UL; }
        return false;
    }
#if HAS_TRANSMISSION
    if (transmitted > 0.0) {
        float p = reflected > 0.0 ? clamp(reflected / (reflected + transmitted), 0.05, 0.95) : 0.0;
        reflect_ = rng_float(rng) < p;
        float chosen = reflect_ ? p : 1.0 - p;
        bool alive = false;
        for (int c = 0; c < N_CHANNELS; ++c) {
            vec3 ars = side_optics(material, uint(c), front);
            float share = reflect_ ? ars.y : ars.z;
            uint64_t before = power[c];
            uint64_t after = uint64_t(max(0.0, float(before) * (share / chosen) + rng_float(rng)));
            if (after > before) { LEDGER_ADD(LEDGER_REWEIGHT_GAIN, c, after - before); }
            else { LEDGER_ADD(LEDGER_REWEIGHT_LOST, c, before - after); }
            power[c] = after;
            alive = alive || after != 0UL;
        }
        return alive;
    }
#endif
    return true;
}
#endif

#if USE_MIN_POWER || USE_ROULETTE
// Minimum-power cut, or Russian roulette (survivors raised to the threshold: unbiased).
bool survive_single(inout uint64_t power, uint channel, inout Rng rng) {
    float left = float(power) / UNIT;
#if USE_ROULETTE
    if (left < u_roulette) {
        if (rng_float(rng) * u_roulette < left) {
            uint64_t raised = uint64_t(u_roulette * UNIT);
            if (raised > power) LEDGER_ADD(LEDGER_ROULETTE_GAIN, channel, raised - power);
            power = max(raised, power);
            return true;
        }
        LEDGER_ADD(LEDGER_ROULETTE_LOST, channel, power);
        return false;
    }
#else
    if (left < u_min_power) { LEDGER_ADD(LEDGER_CUT_POWER, channel, power); return false; }
#endif
    return true;
}

#if SPECTRAL_FULL
bool survive_full(inout uint64_t power[N_CHANNELS], inout Rng rng) {
    float left = 0.0;
    for (int c = 0; c < N_CHANNELS; ++c) left += float(power[c]);
    left /= UNIT;
#if USE_ROULETTE
    if (left < u_roulette) {
        bool lives = rng_float(rng) * u_roulette < left;
        float scale = u_roulette / max(left, 1e-30);
        for (int c = 0; c < N_CHANNELS; ++c) {
            if (lives) {
                uint64_t raised = uint64_t(float(power[c]) * scale + rng_float(rng));
                if (raised > power[c]) { LEDGER_ADD(LEDGER_ROULETTE_GAIN, c, raised - power[c]); }
                else { LEDGER_ADD(LEDGER_ROULETTE_LOST, c, power[c] - raised); }
                power[c] = raised;
            } else {
                LEDGER_ADD(LEDGER_ROULETTE_LOST, c, power[c]);
            }
        }
        return lives;
    }
#else
    if (left < u_min_power) {
        for (int c = 0; c < N_CHANNELS; ++c) LEDGER_ADD(LEDGER_CUT_POWER, c, power[c]);
        return false;
    }
#endif
    return true;
}
#endif
#endif
