// Closest-hit traversal of a binary BVH whose nodes store both children's boxes (one fetch tests
// two boxes). Node i = 4 vec4: (left min, left code), (left max, right code), (right min, -),
// (right max, -). Code >= 0: inner node index; code < 0: leaf, ~code = first << 3 | (count - 1).
// Triangles: 3 vec4 each (v0, e1 = v1 - v0, e2 = v2 - v0), in leaf order.

#ifndef STACK_SIZE
#define STACK_SIZE 64
#endif

#ifndef GF_CONTRACT
#error the GPU contract (gpu/contract.py) is missing: assemble with gpu/shader_source.py
#endif
// Nodes and triangles are read as buffer textures over the same buffers where the trace chose
// so (GEOMETRY_TEXTURES, gpu/buffer_textures.py: texelFetch costs less than a divergent SSBO read
// on llvmpipe), else as storage buffers. The nodes' texture is RGBA32UI: their child codes, as
// float bits, are NaN patterns that a float texture fetch need not keep.
#ifndef GEOMETRY_TEXTURES
#define GEOMETRY_TEXTURES 0
#endif
#if GEOMETRY_TEXTURES
layout(binding = TEXTURE_UNIT_BVH_NODES) uniform usamplerBuffer bvh_node_texels;
layout(binding = TEXTURE_UNIT_TRIANGLES) uniform samplerBuffer triangle_texels;
#define BVH_NODE(i) uintBitsToFloat(texelFetch(bvh_node_texels, (i)))
#define TRIANGLE(i) texelFetch(triangle_texels, (i))
#else
layout(std430, binding = BINDING_BVH_NODES) readonly buffer BvhNodes { vec4 bvh_nodes[]; };
layout(std430, binding = BINDING_TRIANGLES) readonly buffer Triangles { vec4 triangles[]; };
#define BVH_NODE(i) bvh_nodes[i]
#define TRIANGLE(i) triangles[i]
#endif

struct Hit { float t; int tri; float u; float v; int inst; };  // u, v: barycentrics; inst: instance or -1

// Work counters (COUNT_TRAVERSAL, a benchmark diagnostic): BVH nodes visited (each visit tests the
// node's two child boxes) and ray-triangle tests of this invocation's closest-hit traversals.
#ifndef COUNT_TRAVERSAL
#define COUNT_TRAVERSAL 0
#endif
#if COUNT_TRAVERSAL
uint node_visits = 0u, triangle_tests = 0u;
#define COUNT_VISIT node_visits += 1u
#define COUNT_TESTS(n) triangle_tests += uint(n)
#else
#define COUNT_VISIT
#define COUNT_TESTS(n)
#endif

// Möller & Trumbore (1997). Float32 edges rebuilt from (v0, e1, e2) do not meet exactly, so the
// barycentric bounds are widened by BARY_EPS: at 1e-7 a closed sphere leaked ~1e-7 of segments, at
// 1e-5 none of 1.2e7 (the overlap only lets the nearer of two faces win at a shared edge).
#define BARY_EPS 1e-5
void intersect_triangle(int t, vec3 o, vec3 d, int skip_tri, inout Hit hit) {
    int at = TRIANGLE_VEC4S * t;
    vec3 v0 = TRIANGLE(at).xyz, e1 = TRIANGLE(at + 1).xyz, e2 = TRIANGLE(at + 2).xyz;
    vec3 p = cross(d, e2);
    float det = dot(e1, p);
    if (abs(det) < 1e-30) return;
    float inv_det = 1.0 / det;
    vec3 s = o - v0;
    float u = dot(s, p) * inv_det;
    vec3 q = cross(s, e1);
    float v = dot(d, q) * inv_det;
    float tt = dot(e2, q) * inv_det;
    if (u >= -BARY_EPS && v >= -BARY_EPS && u + v <= 1.0 + BARY_EPS && tt > 0.0 && tt < hit.t && t != skip_tri) {
        hit.t = tt;
        hit.tri = t;
        hit.u = u;
        hit.v = v;
    }
}

// llvmpipe (Mesa gallivm) ends the loops of an invocation once they have run 65535 iterations in
// all, so a photon's path there is limited to ~65535 / (loop iterations per segment) segments
// (~2800 in a 12-triangle box; the ledger check then fails loudly). Writing this loop out by hand
// raised that limit but made tracing 2.7× slower on llvmpipe (PERFORMANCE.md), so it stays a loop.
void intersect_leaf(int code, vec3 o, vec3 d, int skip_tri, inout Hit hit) {
    int c = ~code;
    int first = c >> 3;
    int last = first + (c & 7);
    COUNT_TESTS(last - first + 1);
    for (int t = first; t <= last; ++t) intersect_triangle(t, o, d, skip_tri, hit);
}

// A leaf of a prototype whose triangles start at ``base`` (instances.glsl).
void intersect_leaf_at(int code, int base, vec3 o, vec3 d, int skip_tri, inout Hit hit) {
    int c = ~code;
    int first = base + (c >> 3);
    int last = first + (c & 7);
    COUNT_TESTS(last - first + 1);
    for (int t = first; t <= last; ++t) intersect_triangle(t, o, d, skip_tri, hit);
}

vec3 safe_inverse(vec3 d) {  // 1/d without 0 * inf = NaN in the slab test for axis-parallel rays
    return 1.0 / mix(d, vec3(1e-30), lessThan(abs(d), vec3(1e-30)));
}

bool slab(vec3 bmin, vec3 bmax, vec3 o, vec3 inv_d, float t_max, out float t_near) {
    vec3 t0 = (bmin - o) * inv_d;
    vec3 t1 = (bmax - o) * inv_d;
    vec3 lo = min(t0, t1), hi = max(t0, t1);
    t_near = max(max(lo.x, lo.y), max(lo.z, 0.0));
    return t_near <= min(min(hi.x, hi.y), min(hi.z, t_max));
}

// After a node's two child boxes were tested (hit flags hl, hr at distances tl, tr): go to the
// nearer child hit and push the other, or pop the stack; leaves the traversal loop when it is
// empty. Shared by the closest-hit, sensor and instance traversals.
#define BVH_NEXT(hl, hr, tl, tr, left, right, node, stack, sp)      \
    if (hl && hr) {                                                 \
        stack[sp++] = tl <= tr ? right : left;                      \
        node = tl <= tr ? left : right;                             \
    } else if (hl) {                                                \
        node = left;                                                \
    } else if (hr) {                                                \
        node = right;                                               \
    } else {                                                        \
        if (sp == 0) break;                                         \
        node = stack[--sp];                                         \
    }

Hit trace_closest(vec3 o, vec3 d, int skip_tri) {
    Hit hit; hit.t = 3.0e38; hit.tri = -1; hit.u = 0.0; hit.v = 0.0; hit.inst = -1;
    vec3 inv_d = safe_inverse(d);
    int stack[STACK_SIZE];
    int sp = 0;
    int node = 0;
    while (true) {
        COUNT_VISIT;
        vec4 a = BVH_NODE(BVH_NODE_VEC4S * node), b = BVH_NODE(BVH_NODE_VEC4S * node + 1);
        vec4 c = BVH_NODE(BVH_NODE_VEC4S * node + 2), e = BVH_NODE(BVH_NODE_VEC4S * node + 3);
        int left = floatBitsToInt(a.w), right = floatBitsToInt(b.w);
        float tl, tr;
        bool hl = slab(a.xyz, b.xyz, o, inv_d, hit.t, tl);
        bool hr = slab(c.xyz, e.xyz, o, inv_d, hit.t, tr);
        if (hl && left < 0) { intersect_leaf(left, o, d, skip_tri, hit); hl = false; }
        if (hr && right < 0) {
            intersect_leaf(right, o, d, skip_tri, hit);
            hr = false;
            hl = hl && tl <= hit.t;
        }
        BVH_NEXT(hl, hr, tl, tr, left, right, node, stack, sp);  // STACK_SIZE is set from the tree depth
    }
    return hit;
}
