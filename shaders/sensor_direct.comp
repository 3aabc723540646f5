#version 430
// Sensors' direct light by shadow rays (next-event estimation; gpu/sensor_direct.py). One
// invocation per (sensor triangle, point, lamp): a stratified point x of the triangle (Owen-
// scrambled Sobol' points, a new scramble per batch and triangle), a sample of the lamp toward x
// (shaders/lamp_toward.glsl), and a shadow ray from the lamp to x through the scene: opaque
// surfaces stop it; at each surface with a direct (unscattered) transmission share it goes on
// with (1 - A)(1 - cumulative scattered shares) of each channel, as a photon goes straight on
// through a cover in expectation; at most max_depth - 1 such crossings, as a photon is cut at its
// max_depth-th interaction. What arrives is added to the cell's tally in the photons' units, so
// that the accumulator reads photons' indirect light and shadow rays' direct light as one sum.
#extension GL_ARB_gpu_shader_int64 : require

#ifndef WORKGROUP_SIZE
#define WORKGROUP_SIZE 64
#endif
#ifndef SPECTRAL_FULL
#define SPECTRAL_FULL 0
#endif
#ifndef SPECTRAL_SAMPLED
#define SPECTRAL_SAMPLED 0
#endif
#ifndef HAS_INSTANCES
#define HAS_INSTANCES 0
#endif
#ifndef SENSOR_POINTS  // points per sensor triangle, lamp and batch
#define SENSOR_POINTS 16
#endif
#ifndef HAS_DIRECT_TRANSMISSION
#define HAS_DIRECT_TRANSMISSION 0
#endif

#include "rng.glsl"
#include "tally.glsl"
#include "bvh.glsl"
#include "lamps.glsl"
#include "surface.glsl"
#if HAS_INSTANCES
#include "instances.glsl"
#endif
#include "sensors.glsl"
#include "lamp_toward.glsl"
layout(local_size_x = WORKGROUP_SIZE) in;

uniform uint u_invocations;    // samples in this dispatch
uniform uint u_offset;         // index of its first among the batch's sensor triangles × points × lamps
uniform uint u_batch_photons;  // photons of the batch the direct light is added to
uniform uint u_first_lo;       // global index of this dispatch's first shadow-ray sample (64-bit)
uniform uint u_first_hi;
uniform uint u_seed_lo;
uniform uint u_seed_hi;
uniform uvec2 u_scramble;      // the batch's Owen-scramble seeds
uniform int u_max_depth;

// Transmission per channel of the straight path y -> x (0: blocked).
void shadow_ray(vec3 y, vec3 d, vec3 x, out float trans[N_CHANNELS]) {
    for (int c = 0; c < N_CHANNELS; ++c) trans[c] = 1.0;
    vec3 o = y;
    int skip_tri = -1, skip_inst = -1, crossings = 0;
    while (true) {
        float left = dot(x - o, d);
        if (left <= 0.0) return;
#if HAS_INSTANCES
        Hit hit = trace_nearer_instanced(o, d, skip_tri, skip_inst, left);
#else
        Hit hit = trace_nearer(o, d, skip_tri, left);
#endif
        if (hit.tri < 0) return;  // nothing before x
        bool through = HAS_DIRECT_TRANSMISSION != 0 && ++crossings < u_max_depth;
        if (!through) break;
#if HAS_INSTANCES
        vec3 v0, e1, e2, n;
        uvec2 info;
        instance_hit_geometry(hit, v0, e1, e2, n, info);
#else
        vec3 v0 = TRIANGLE(TRIANGLE_VEC4S * hit.tri).xyz;
        vec3 e1 = TRIANGLE(TRIANGLE_VEC4S * hit.tri + 1).xyz, e2 = TRIANGLE(TRIANGLE_VEC4S * hit.tri + 2).xyz;
        vec3 n = normalize(cross(e1, e2));
#endif
        bool front = dot(d, n) < 0.0;
        uint material = tri_material[hit.tri];
        float cos_i = abs(dot(d, n));
        bool any_ = false;
        for (int c = 0; c < N_CHANNELS; ++c) {
            vec4 rec = side_record(material, uint(c), front, cos_i);
            trans[c] *= (1.0 - rec.x) * (1.0 - rec.w);
            any_ = any_ || trans[c] > 0.0;
        }
        if (!any_) return;
        o = scatter_origin(hit, v0, e1, e2, front ? -n : n);
        skip_tri = hit.tri;
        skip_inst = hit.inst;
    }
    for (int c = 0; c < N_CHANNELS; ++c) trans[c] = 0.0;
}

void main() {
    uint k = gl_GlobalInvocationID.x;
    if (k >= u_invocations) return;
    uint index = u_offset + k;
    uint lamp = index % uint(N_LAMPS), sample_ = index / uint(N_LAMPS);
    uint tri = sample_ / uint(SENSOR_POINTS), point = sample_ % uint(SENSOR_POINTS);
    uint64_t seed = (uint64_t(u_seed_hi) << 32u) | uint64_t(u_seed_lo);
    uint64_t first = (uint64_t(u_first_hi) << 32u) | uint64_t(u_first_lo);
    Rng rng = rng_for_photon(splitmix64(seed ^ 0x5AD0A5E7D12EC7UL), first + uint64_t(k));
    int at = SENSOR_TRI_BASE + TRIANGLE_VEC4S * int(tri);
    vec4 a = SENSOR_GEOMETRY(at), b = SENSOR_GEOMETRY(at + 1), c = SENSOR_GEOMETRY(at + 2);
    // The same stratified points for every lamp of a triangle; a scramble per (batch, triangle).
    uvec2 key = u_scramble ^ uvec2(uint(splitmix64(uint64_t(tri) + 1UL)), uint(splitmix64(uint64_t(tri) + 7UL)));
    vec2 q = sobol2(point, key);
    float root = sqrt(q.x);  // uniform on the triangle (Turk 1990 / Osada et al. 2002)
    vec3 x = a.xyz + b.xyz * (root * (1.0 - q.y)) + c.xyz * (root * q.y);
    vec3 normal_area = cross(b.xyz, c.xyz);  // |.| = 2 × area
    vec3 y, d;
    float dist, g;
    if (!lamp_toward(lamp, x, rng, y, d, dist, g)) return;
    float cos_c = dot(d, normal_area);
    if (b.w == 0.0 && cos_c >= 0.0) return;  // one-sided: only light arriving on the front
    // Flux fraction into this triangle's share of the cell: E/Φ × area / points.
    double fraction = double(g) * double(abs(cos_c)) * (0.5LF / double(SENSOR_POINTS));
    if (!(fraction > 0.0LF)) return;
    float trans[N_CHANNELS];
    shadow_ray(y, d, x, trans);
    uint cell = floatBitsToUint(a.w);
    for (int ch = 0; ch < N_CHANNELS; ++ch) {
        double units = double(u_batch_photons) * double(DIRECT_UNITS(lamp, ch))
            * fraction * double(trans[ch]);
        if (units > 0.0LF) TALLY_ADD(sensor_tally, cell * uint(N_CHANNELS) + uint(ch), uint64_t(units + double(rng_float(rng))));
    }
}
