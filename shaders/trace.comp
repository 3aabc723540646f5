#version 430
// Forward photon tracing (GPUFlux light model, paper section 2.1): photons leave the lamps,
// deposit absorbed power at every surface they meet (expected-value absorption) and scatter
// diffusely, until they escape, are cut by depth, by minimum power, or by Russian roulette.
#extension GL_ARB_gpu_shader_int64 : require

#ifndef WORKGROUP_SIZE
#define WORKGROUP_SIZE 64
#endif
// Spectral strategy: SPECTRAL_FULL = each photon carries all N_CHANNELS buckets; otherwise one
// channel per photon: the sampled bucket (SPECTRAL_SAMPLED) or the lamp's spectrum group (grey scenes).
#ifndef SPECTRAL_FULL
#define SPECTRAL_FULL 0
#endif
#ifndef SPECTRAL_SAMPLED
#define SPECTRAL_SAMPLED 0
#endif
#ifndef HAS_TRANSMISSION
#define HAS_TRANSMISSION 1
#endif
#ifndef HAS_FACE_TALLY
#define HAS_FACE_TALLY 1
#endif
#ifndef USE_ROULETTE
#define USE_ROULETTE 0
#endif
#ifndef USE_MIN_POWER
#define USE_MIN_POWER 0
#endif
// Lamp kinds: HAS_<KIND> from gpu/contract.py LAMP_KINDS, 1 unless the features say otherwise.
#ifndef HAS_SENSORS
#define HAS_SENSORS 0
#endif
#ifndef HAS_INSTANCES
#define HAS_INSTANCES 0
#endif
#ifndef COUNT_TRAVERSAL
#define COUNT_TRAVERSAL 0
#endif
// SENSOR_DIRECT_RAYS: the sensors' direct light comes from shadow rays (shaders/sensor_direct.comp),
// so a photon crosses sensors unrecorded while it is still on the line it was emitted along
// (straight through covers included); once it has scattered, what it carries is indirect light.
#ifndef SENSOR_DIRECT_RAYS
#define SENSOR_DIRECT_RAYS 0
#endif

#include "rng.glsl"
#include "tally.glsl"
#include "bvh.glsl"
#include "lamps.glsl"
layout(local_size_x = WORKGROUP_SIZE) in;

uniform uint u_photons;        // photons in this dispatch
uniform uint u_first_lo;       // global index of this dispatch's first photon (64-bit)
uniform uint u_first_hi;
uniform uint u_seed_lo;
uniform uint u_seed_hi;
uniform int u_max_depth;       // surface interactions per photon
uniform uint u_batch_offset;   // index of this dispatch's first photon within its batch (STRATIFIED)
uniform uvec2 u_scramble;      // the batch's Owen-scramble seeds (STRATIFIED)

#include "surface.glsl"
#if HAS_INSTANCES
#include "instances.glsl"
#endif
#if HAS_SENSORS
#include "sensors.glsl"
#endif

// New direction after a surface event (shaders/surface.glsl): Lambertian about the outgoing side's
// normal; mirror, or a Phong lobe cos^n about the mirror direction (directions below the surface
// are drawn again, so the specular share stays above it); or straight on.
vec3 scatter_direction(int event, vec3 d, vec3 n_in, vec3 n_out, uint material, inout Rng rng) {
#if HAS_DIRECT_TRANSMISSION
    if (event == EV_DIRECT_T) return d;
#endif
#if HAS_SPECULAR
    if (event == EV_SPECULAR_R) {
        vec3 mirror = d - 2.0 * dot(d, n_in) * n_in;
#if HAS_GLOSSY
        float shininess = material_params(material).y;
        if (shininess >= 0.0) {
            for (int tries = 0; tries < 32; ++tries) {
                float cos_a = pow(max(rng_float(rng), 1e-30), 1.0 / (shininess + 1.0));
                vec3 lobe = direction_about(mirror, cos_a, TWO_PI * rng_float(rng));
                if (dot(lobe, n_out) > 0.0) return lobe;
            }
        }
#endif
        return normalize(mirror);
    }
#endif
    return cosine_direction(n_out, rng_float(rng), rng_float(rng));
}

// Persistent lanes (PERSISTENT_LANES): each invocation traces photons k, k + stride, ... of the
// dispatch, one segment per turn of one loop, and starts its next photon in the turn after one
// ends, so the lanes of a SIMD group (8 on llvmpipe, a warp on a GPU) stay busy while the longest
// path among them finishes. Each photon's random numbers and Sobol' point depend on its index
// only, and tallies are integer atomics: the answers do not depend on which lane traced what.
// Without it, stride = u_photons: one photon per invocation.
#ifndef PERSISTENT_LANES
#define PERSISTENT_LANES 0
#endif

// Suspended photons (RESUME_SEGMENTS, gpu/photon_resume.py): on a device that ends an
// invocation's loops after a fixed count (llvmpipe before Mesa 25), an invocation traces at most
// RESUME_SEGMENTS segments of its photon, then writes the photon's state to the resume buffer and
// ends; the next pass (u_resume_pass = 1) reads it back and goes on. The record: o, d, depth,
// skip_tri, skip_inst, channel, the Rng's two words, the direct flag, a spare word, then the power
// per channel (two words each).
#ifndef RESUME_SEGMENTS
#define RESUME_SEGMENTS 0
#endif
#if RESUME_SEGMENTS
layout(std430, binding = BINDING_RESUME) buffer Resume { uint resume[]; };  // [0]: photons suspended
uniform uint u_resume_pass;    // 0: new photons; 1: the photons the last pass suspended
uniform uint u_resume_in;      // first word of the record area read (u_resume_pass = 1)
uniform uint u_resume_out;     // first word of the record area written
#if SPECTRAL_FULL
#define RESUME_RECORD_WORDS (RESUME_STATE_WORDS + 2 * N_CHANNELS)
#else
#define RESUME_RECORD_WORDS (RESUME_STATE_WORDS + 2)
#endif
void put64(uint at, uint64_t x) { resume[at] = uint(x); resume[at + 1u] = uint(x >> 32u); }
uint64_t get64(uint at) { return uint64_t(resume[at]) | (uint64_t(resume[at + 1u]) << 32u); }
#endif

void main() {
    uint k = gl_GlobalInvocationID.x;
    if (k >= u_photons) return;
#if PERSISTENT_LANES
    uint stride = gl_NumWorkGroups.x * uint(WORKGROUP_SIZE);
#else
    uint stride = u_photons;
#endif
    uint64_t seed = (uint64_t(u_seed_hi) << 32u) | uint64_t(u_seed_lo);
    uint64_t first_photon = (uint64_t(u_first_hi) << 32u) | uint64_t(u_first_lo);
    Rng rng;
    vec3 o, d;
#if SPECTRAL_FULL
    uint64_t power[N_CHANNELS];
#else
    uint64_t power;
    uint channel;
#endif
    int depth = 0, skip_tri = -1, skip_inst = -1;
    bool start = true, direct = true;
    uint64_t segments = 0UL;
#if RESUME_SEGMENTS
    uint here = 0u;  // segments of the current photon traced by this invocation
#endif
    while (true) {
#if RESUME_SEGMENTS
        if (start && u_resume_pass != 0u) {  // a photon the last pass suspended: its state as it was
            start = false;
            uint at = u_resume_in + k * uint(RESUME_RECORD_WORDS);
            o = uintBitsToFloat(uvec3(resume[at], resume[at + 1u], resume[at + 2u]));
            d = uintBitsToFloat(uvec3(resume[at + 3u], resume[at + 4u], resume[at + 5u]));
            depth = int(resume[at + 6u]);
            skip_tri = int(resume[at + 7u]);
            skip_inst = int(resume[at + 8u]);
            rng.state = get64(at + 10u);
            rng.inc = get64(at + 12u);
            direct = resume[at + 14u] != 0u;
#if SPECTRAL_FULL
            for (int c = 0; c < N_CHANNELS; ++c) power[c] = get64(at + uint(RESUME_STATE_WORDS + 2 * c));
#else
            channel = resume[at + 9u];
            power = get64(at + uint(RESUME_STATE_WORDS));
#endif
        }
#endif
        if (start) {  // a new photon: lamp, origin, direction, power
            start = false;
            depth = 0;
            skip_tri = -1;
            skip_inst = -1;
            direct = true;
            rng = rng_for_photon(seed, first_photon + uint64_t(k));
            uint lamp = pick_lamp(rng_float(rng));
            TALLY_ADD(ledger_tally, LEDGER_LAMP_COUNT + int(lamp), 1UL);
#if STRATIFIED
            vec2 first = sobol2(u_batch_offset + k, u_scramble);
#else
            vec2 first = vec2(rng_float(rng), rng_float(rng));
#endif
            emit_photon(lamp, first, rng, o, d);
#if SPECTRAL_FULL
            for (int c = 0; c < N_CHANNELS; ++c) power[c] = lamp_units[uint(c) + uint(N_CHANNELS) * lamp];
#else
            power = 4294967296UL;
#if SPECTRAL_SAMPLED
            channel = pick_channel(lamp, rng_float(rng));
            LEDGER_ADD(LEDGER_EMITTED, channel, power);
#else
            channel = uint(floatBitsToInt(lamps[LAMP_STRIDE * lamp + 3u].w));
#endif
#endif
        }
#if HAS_INSTANCES
        Hit hit = trace_closest_instanced(o, d, skip_tri, skip_inst);
#else
        Hit hit = trace_closest(o, d, skip_tri);
#endif
        segments += 1UL;
#if HAS_SENSORS
#if SENSOR_DIRECT_RAYS
        if (!direct)
#endif
#if SPECTRAL_FULL
        record_sensors(o, d, hit.t, power);
#else
        record_sensors(o, d, hit.t, power, channel);
#endif
#endif
        bool ended = true;
        if (hit.tri < 0) {
#if SPECTRAL_FULL
            for (int c = 0; c < N_CHANNELS; ++c) LEDGER_ADD(LEDGER_ESCAPED, c, power[c]);
#else
            LEDGER_ADD(LEDGER_ESCAPED, channel, power);
#endif
        } else {
#if HAS_INSTANCES
            vec3 v0, e1, e2, n;
            uvec2 info;
            instance_hit_geometry(hit, v0, e1, e2, n, info);
#else
            vec3 v0 = TRIANGLE(TRIANGLE_VEC4S * hit.tri).xyz;
            vec3 e1 = TRIANGLE(TRIANGLE_VEC4S * hit.tri + 1).xyz, e2 = TRIANGLE(TRIANGLE_VEC4S * hit.tri + 2).xyz;
            vec3 n = normalize(cross(e1, e2));
            uvec2 info = tri_info[hit.tri];
#endif
            bool front = dot(d, n) < 0.0;
            vec3 n_in = front ? n : -n;  // normal on the side the photon came from
            uint material = tri_material[hit.tri];
            float cos_i = abs(dot(d, n));
            int event;
#if SPECTRAL_FULL
            bool goes_on = interact_full(power, material, front, cos_i, info, rng, event);
#else
            bool goes_on = interact_single(power, channel, material, front, cos_i, info, rng, event);
#endif
            if (goes_on && depth + 1 >= u_max_depth) {
#if SPECTRAL_FULL
                for (int c = 0; c < N_CHANNELS; ++c) LEDGER_ADD(LEDGER_CUT_DEPTH, c, power[c]);
#else
                LEDGER_ADD(LEDGER_CUT_DEPTH, channel, power);
#endif
                goes_on = false;
            }
#if USE_MIN_POWER || USE_ROULETTE
#if SPECTRAL_FULL
            if (goes_on) goes_on = survive_full(power, rng);
#else
            if (goes_on) goes_on = survive_single(power, channel, rng);
#endif
#endif
            if (goes_on) {
                bool reflected = event == EV_DIFFUSE_R || event == EV_SPECULAR_R;
                vec3 n_out = reflected ? n_in : -n_in;
                d = scatter_direction(event, d, n_in, n_out, material, rng);
                o = scatter_origin(hit, v0, e1, e2, n_out);
                skip_tri = hit.tri;
                skip_inst = hit.inst;
                depth += 1;
                direct = direct && event == EV_DIRECT_T;
                ended = false;
#if RESUME_SEGMENTS
                if (++here >= uint(RESUME_SEGMENTS)) {  // suspend: the next pass goes on from here
                    uint at = u_resume_out + atomicAdd(resume[0], 1u) * uint(RESUME_RECORD_WORDS);
                    uvec3 ob = floatBitsToUint(o), db = floatBitsToUint(d);
                    resume[at] = ob.x; resume[at + 1u] = ob.y; resume[at + 2u] = ob.z;
                    resume[at + 3u] = db.x; resume[at + 4u] = db.y; resume[at + 5u] = db.z;
                    resume[at + 6u] = uint(depth);
                    resume[at + 7u] = uint(skip_tri);
                    resume[at + 8u] = uint(skip_inst);
                    put64(at + 10u, rng.state);
                    put64(at + 12u, rng.inc);
                    resume[at + 14u] = direct ? 1u : 0u;
#if SPECTRAL_FULL
                    for (int c = 0; c < N_CHANNELS; ++c) put64(at + uint(RESUME_STATE_WORDS + 2 * c), power[c]);
#else
                    resume[at + 9u] = channel;
                    put64(at + uint(RESUME_STATE_WORDS), power);
#endif
                    ended = true;
                }
#endif
            }
        }
        if (ended) {
#if RESUME_SEGMENTS
            here = 0u;
#endif
            k += stride;
            if (k >= u_photons) break;
            start = true;
        }
    }
    TALLY_ADD(ledger_tally, LEDGER_SEGMENTS, segments);
#if COUNT_TRAVERSAL
    TALLY_ADD(traversal_tally, 0, uint64_t(node_visits));
    TALLY_ADD(traversal_tally, 1, uint64_t(triangle_tests));
#endif
}
