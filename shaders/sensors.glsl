// Virtual sensors (core/sensor.py): every cell a path segment crosses gets the photon's power,
// so a cell's tally is the radiant flux through it. Sensors have their own BVH (layout as
// bvh.glsl, nodes then triangles in one buffer; triangle v0.w = cell slot bits, e1.w = 1 for a
// two-sided cell) and never change the photon or draw random numbers.

#ifndef SENSOR_TRI_BASE
#define SENSOR_TRI_BASE 0
#endif
#ifndef SENSOR_STACK_SIZE
#define SENSOR_STACK_SIZE 64
#endif

#ifndef GF_CONTRACT
#error the GPU contract (gpu/contract.py) is missing: assemble with gpu/shader_source.py
#endif
#if GEOMETRY_TEXTURES  // as the scene's nodes (bvh.glsl); RGBA32UI, as nodes and cell slots are int bits
layout(binding = TEXTURE_UNIT_SENSOR_GEOMETRY) uniform usamplerBuffer sensor_texels;
#define SENSOR_GEOMETRY(i) uintBitsToFloat(texelFetch(sensor_texels, (i)))
#else
layout(std430, binding = BINDING_SENSOR_GEOMETRY) readonly buffer SensorGeometry { vec4 sensor_geometry[]; };
#define SENSOR_GEOMETRY(i) sensor_geometry[i]
#endif
layout(std430, binding = BINDING_SENSOR_TALLY) buffer SensorTally { uint sensor_tally[]; };

// Cell of sensor triangle t crossed by the segment o + s d, 0 < s < t_max, or -1. Exact
// barycentric bounds (no BARY_EPS): cells share edges, and a widened test would count a ray
// along an edge twice.
int sensor_cell(int t, vec3 o, vec3 d, float t_max) {
    int at = SENSOR_TRI_BASE + TRIANGLE_VEC4S * t;
    vec4 a = SENSOR_GEOMETRY(at), b = SENSOR_GEOMETRY(at + 1), c = SENSOR_GEOMETRY(at + 2);
    vec3 p = cross(d, c.xyz);
    float det = dot(b.xyz, p);
    if (abs(det) < 1e-30) return -1;
    if (b.w == 0.0 && det < 0.0) return -1;  // one-sided: only light arriving on the front (d · n < 0)
    float inv_det = 1.0 / det;
    vec3 s = o - a.xyz;
    float u = dot(s, p) * inv_det;
    vec3 q = cross(s, b.xyz);
    float v = dot(d, q) * inv_det;
    float tt = dot(c.xyz, q) * inv_det;
    if (u >= 0.0 && v >= 0.0 && u + v <= 1.0 && tt > 0.0 && tt < t_max) return floatBitsToInt(a.w);
    return -1;
}

#if SPECTRAL_FULL
void sensor_add(int cell, uint64_t power[N_CHANNELS]) {
    for (int ch = 0; ch < N_CHANNELS; ++ch) TALLY_ADD(sensor_tally, uint(cell) * uint(N_CHANNELS) + uint(ch), power[ch]);
}
#define SENSOR_POWER uint64_t power[N_CHANNELS]
#define SENSOR_ADD(cell) sensor_add(cell, power)
#else
#define SENSOR_POWER uint64_t power, uint channel
#define SENSOR_ADD(cell) TALLY_ADD(sensor_tally, uint(cell) * uint(N_CHANNELS) + channel, power)
#endif

void record_sensors(vec3 o, vec3 d, float t_max, SENSOR_POWER) {
    vec3 inv_d = safe_inverse(d);
    int stack[SENSOR_STACK_SIZE];
    int sp = 0;
    int node = 0;
    while (true) {
        vec4 a = SENSOR_GEOMETRY(BVH_NODE_VEC4S * node), b = SENSOR_GEOMETRY(BVH_NODE_VEC4S * node + 1);
        vec4 c = SENSOR_GEOMETRY(BVH_NODE_VEC4S * node + 2), e = SENSOR_GEOMETRY(BVH_NODE_VEC4S * node + 3);
        int left = floatBitsToInt(a.w), right = floatBitsToInt(b.w);
        float tl, tr;
        // A one-leaf tree is packed with an inverted empty right box (gpu/packing.py pack_nodes),
        // which slab() would accept: closest-hit tracing shrugs that off, counting cells must not.
        bool hl = slab(a.xyz, b.xyz, o, inv_d, t_max, tl) && all(lessThanEqual(a.xyz, b.xyz));
        bool hr = slab(c.xyz, e.xyz, o, inv_d, t_max, tr) && all(lessThanEqual(c.xyz, e.xyz));
        for (int side = 0; side < 2; ++side) {
            int code = side == 0 ? left : right;
            if ((side == 0 ? hl : hr) && code < 0) {
                int first = (~code) >> 3, last = first + ((~code) & 7);
                for (int t = first; t <= last; ++t) {
                    int cell = sensor_cell(t, o, d, t_max);
                    if (cell >= 0) SENSOR_ADD(cell);
                }
                if (side == 0) hl = false; else hr = false;
            }
        }
        BVH_NEXT(hl, hr, tl, tr, left, right, node, stack, sp);
    }
}
