// Surface interaction (core/material.py, core/cover.py): per side (front = side the triangle
// normal points to) the absorbed share A is deposited as an expected value; the photon goes on with
// the rest as one of four events: diffuse reflection, specular (mirror or Phong lobe) reflection,
// diffuse transmission, direct (unscattered) transmission. Fresnel covers form A and the event
// shares at each hit's angle. Power is integer, so what is deposited, carried on and cut always
// sums exactly to what was emitted.

#define EV_DIFFUSE_R 0
#define EV_SPECULAR_R 1
#define EV_DIFFUSE_T 2
#define EV_DIRECT_T 3
#define KIND_FRESNEL 1
#ifndef HAS_SPECULAR
#define HAS_SPECULAR 0
#endif
#ifndef HAS_DIRECT_TRANSMISSION
#define HAS_DIRECT_TRANSMISSION 0
#endif
#ifndef HAS_GLOSSY
#define HAS_GLOSSY 0
#endif
#ifndef HAS_FRESNEL
#define HAS_FRESNEL 0
#endif
uniform uint u_optics_params_base;  // index of the first material's parameters in optics[]
#define MANY_EVENTS (HAS_SPECULAR || HAS_DIRECT_TRANSMISSION)

#ifndef GF_CONTRACT
#error the GPU contract (gpu/contract.py) is missing: assemble with gpu/shader_source.py
#endif
layout(std430, binding = BINDING_TRI_INFO) readonly buffer TriInfo { uvec2 tri_info[]; };  // (object, face slot or ~0u)
layout(std430, binding = BINDING_TRI_MATERIAL) readonly buffer TriMaterial { uint tri_material[]; };  // per triangle
// (material, channel, side): absorptance A, then the cumulative shares of the scattered light up
// to diffuse R, specular R, diffuse T (A formed in float64 on the host, so a tiny absorptance next
// to R ~ 1 survives float32; see gpu/packing.py shader_optics). A Fresnel cover's record holds its
// internal transmittance at normal incidence in x. After all records: per material (kind,
// shininess or -1 for a mirror, refractive index, haze).
layout(std430, binding = BINDING_OPTICS) readonly buffer Optics { vec4 optics[]; };
#if SPECTRAL_FULL
// (lamp, channel) initial power
layout(std430, binding = BINDING_SPECTRAL_TABLE) readonly buffer LampUnits { uint64_t lamp_units[]; };
#endif
#if SPECTRAL_SAMPLED
// (lamp, channel) cumulative
layout(std430, binding = BINDING_SPECTRAL_TABLE) readonly buffer ChannelCdf { float channel_cdf[]; };
uint pick_channel(uint lamp, float u) {
    uint lo = uint(N_CHANNELS) * lamp, hi = lo + uint(N_CHANNELS) - 1u;
    while (lo < hi) {
        uint mid = (lo + hi) >> 1u;
        if (channel_cdf[mid] > u) hi = mid; else lo = mid + 1u;
    }
    return lo - uint(N_CHANNELS) * lamp;
}
#endif

const float UNIT = 4294967296.0;  // fixed-point units per photon power

// Stochastic rounding keeps small deposits unbiased; the result never exceeds what is left. The
// product is formed in double: in float32 a remainder above 2^24 units has an ulp above one unit,
// so the random offset would be rounded away (round-to-nearest, bias up to 2^-24 of the deposit).
uint64_t portion(uint64_t remaining, float fraction, inout Rng rng) {
    if (fraction >= 1.0) return remaining;  // black: float rounding must not leave a remainder
    uint64_t q = uint64_t(max(0.0LF, double(remaining) * double(fraction) + double(rng_float(rng))));
    return min(q, remaining);
}

uniform float u_ray_offset;    // m, least origin offset off a surface after scattering

float max_abs(vec3 x) { return max(max(abs(x.x), abs(x.y)), abs(x.z)); }

// Where a scattered ray starts: the hit point rebuilt from the barycentrics (its distance to the
// triangle's plane then has a float32 error of a few ulps of |v0| + |e1| + |e2|, whatever the ray's
// length), pushed off along the normal by 8 such ulps (2^-20), after Wächter & Binder (2019),
// "A Fast and Robust Method for Avoiding Self-Intersection", Ray Tracing Gems ch. 6. The offset
// follows the local coordinate magnitude, not the scene size: mm detail in a km scene survives.
vec3 scatter_origin(Hit hit, vec3 v0, vec3 e1, vec3 e2, vec3 n_out) {
    vec3 p = v0 + e1 * hit.u + e2 * hit.v;
    float offset = max(u_ray_offset, (max_abs(v0) + max_abs(e1) + max_abs(e2)) * (1.0 / 1048576.0));
    return p + n_out * offset;
}


void deposit(uvec2 info, uint channel, uint64_t absorbed) {
    TALLY_ADD(object_tally, info.x * uint(N_CHANNELS) + channel, absorbed);
#if HAS_FACE_TALLY
    if (info.y != 0xFFFFFFFFu) TALLY_ADD(face_tally, info.y * uint(N_CHANNELS) + channel, absorbed);
#endif
}

vec4 material_params(uint material) { return optics[u_optics_params_base + material]; }

#if HAS_FRESNEL
// A pane in air (core/cover.py): Fresnel r per polarisation, internal transmittance tau0^(1/cos θt),
// multiple reflections summed; reflection specular, transmission diffuse by the haze share.
vec4 fresnel_record(float tau0, float cos_i, float n, float haze) {
    float sin_t = sqrt(max(0.0, 1.0 - cos_i * cos_i)) / n;
    float cos_t = sqrt(max(0.0, 1.0 - sin_t * sin_t));
    float rs = (cos_i - n * cos_t) / (cos_i + n * cos_t), rp = (cos_t - n * cos_i) / (cos_t + n * cos_i);
    float tau = pow(tau0, 1.0 / max(cos_t, 1e-6));
    float big_r = 0.0, big_t = 0.0;
    for (int k = 0; k < 2; ++k) {
        float r = k == 0 ? rs * rs : rp * rp;
        float denom = 1.0 - r * r * tau * tau;
        big_r += 0.5 * (r + (1.0 - r) * (1.0 - r) * r * tau * tau / denom);
        big_t += 0.5 * ((1.0 - r) * (1.0 - r) * tau / denom);
    }
    float scattered = big_r + big_t;
    if (scattered <= 0.0) return vec4(1.0, 1.0, 1.0, 1.0);
    return vec4(max(0.0, 1.0 - scattered), 0.0, big_r / scattered, (big_r + haze * big_t) / scattered);
}
#endif

// (A, cumulative event shares) of one side at incidence cos_i (|cos| of the angle to the normal).
vec4 side_record(uint material, uint channel, bool front, float cos_i) {
    vec4 rec = optics[2u * (material * uint(N_CHANNELS) + channel) + (front ? 0u : 1u)];
#if HAS_FRESNEL
    vec4 p = material_params(material);
    if (int(p.x) == KIND_FRESNEL) rec = fresnel_record(rec.x, cos_i, p.z, p.w);
#endif
    return rec;
}

int pick_event(vec4 rec, float u) {
    return u < rec.y ? EV_DIFFUSE_R : (u < rec.z ? EV_SPECULAR_R : (u < rec.w ? EV_DIFFUSE_T : EV_DIRECT_T));
}

// One channel: absorb, then pick the event by its share. False: the photon is gone.
bool interact_single(inout uint64_t power, uint channel, uint material, bool front, float cos_i, uvec2 info,
                     inout Rng rng, out int event) {
    vec4 rec = side_record(material, channel, front, cos_i);
    uint64_t absorbed = portion(power, rec.x, rng);
    deposit(info, channel, absorbed);
    power -= absorbed;
    event = EV_DIFFUSE_R;
#if HAS_TRANSMISSION || MANY_EVENTS
    event = pick_event(rec, rng_float(rng));
#endif
    return power != 0UL;
}

#if SPECTRAL_FULL
// All channels: absorb per channel; choose one event with probability p_e (the event's share of
// the remaining power, each possible event kept at 0.05 or more) and reweight each channel by
// share_e / p_e. The reweighting is unbiased; its gains and losses go to the ledger.
bool interact_full(inout uint64_t power[N_CHANNELS], uint material, bool front, float cos_i, uvec2 info,
                   inout Rng rng, out int event) {
    vec4 w = vec4(0.0);  // power going to each event
    for (int c = 0; c < N_CHANNELS; ++c) {
        vec4 rec = side_record(material, uint(c), front, cos_i);
        uint64_t absorbed = portion(power[c], rec.x, rng);
        deposit(info, uint(c), absorbed);
        power[c] -= absorbed;
        float left = float(power[c]);
        w += left * vec4(rec.y, rec.z - rec.y, rec.w - rec.z, 1.0 - rec.w);
    }
    event = EV_DIFFUSE_R;
    float total = w.x + w.y + w.z + w.w;
    if (total <= 0.0) {  // nothing scatters: whatever rounding left is absorbed too
        for (int c = 0; c < N_CHANNELS; ++c) { deposit(info, uint(c), power[c]); power[c] = 0UL; }
        return false;
    }
#if HAS_TRANSMISSION || MANY_EVENTS
    vec4 possible = vec4(greaterThan(w, vec4(0.0)));
    if (possible.x + possible.y + possible.z + possible.w > 1.0) {
#if MANY_EVENTS
        vec4 p = max(w / total, 0.05 * possible);
        p /= p.x + p.y + p.z + p.w;
        float u = rng_float(rng);
        event = u < p.x ? EV_DIFFUSE_R : (u < p.x + p.y ? EV_SPECULAR_R : (u < p.x + p.y + p.z ? EV_DIFFUSE_T : EV_DIRECT_T));
        float chosen = p[event];
#else  // diffuse R and T only
        float p = clamp(w.x / total, 0.05, 0.95);
        event = rng_float(rng) < p ? EV_DIFFUSE_R : EV_DIFFUSE_T;
        float chosen = event == EV_DIFFUSE_R ? p : 1.0 - p;
#endif
        bool alive = false;
        for (int c = 0; c < N_CHANNELS; ++c) {
            vec4 rec = side_record(material, uint(c), front, cos_i);
            vec4 shares = vec4(rec.y, rec.z - rec.y, rec.w - rec.z, 1.0 - rec.w);
            uint64_t before = power[c];
            uint64_t after = uint64_t(max(0.0, float(before) * (shares[event] / chosen) + rng_float(rng)));
            if (after > before) { LEDGER_ADD(LEDGER_REWEIGHT_GAIN, c, after - before); }
            else { LEDGER_ADD(LEDGER_REWEIGHT_LOST, c, before - after); }
            power[c] = after;
            alive = alive || after != 0UL;
        }
        return alive;
    }
    event = w.x > 0.0 ? EV_DIFFUSE_R : (w.y > 0.0 ? EV_SPECULAR_R : (w.z > 0.0 ? EV_DIFFUSE_T : EV_DIRECT_T));
#endif
    return true;
}
#endif

#if USE_MIN_POWER || USE_ROULETTE
uniform float u_min_power;     // fraction of initial power below which a photon is cut (USE_MIN_POWER)
uniform float u_roulette;      // fraction of initial power below which roulette plays (USE_ROULETTE)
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
