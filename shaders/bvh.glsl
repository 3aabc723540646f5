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

#ifndef WIDE_BVH
#define WIDE_BVH 0
#endif
// WIDE_BVH: 4-wide nodes (gpu/packing.py pack_wide_nodes, `GREENFLUX_BVH_WIDTH=4`): one vec4
// slab test meets the boxes of all four slots; leaves met are tested at once (their hits shorten
// the ray for the rest), and the inner slots still met are sorted near to far by a five-exchange
// network: the nearest is visited next, the others pushed. Half the visits of the binary tree,
// but on llvmpipe no faster (PERFORMANCE.md): binary nodes are the default.
#define WIDE_EXCHANGE(ta, ca, tb, cb) if (tb < ta) { float t_ = ta; ta = tb; tb = t_; int c_ = ca; ca = cb; cb = c_; }
// The nearest hit closer than t_max (hit.tri = -1: none); shadow rays ask for one before a point.
Hit trace_nearer(vec3 o, vec3 d, int skip_tri, float t_max) {
    Hit hit; hit.t = t_max; hit.tri = -1; hit.u = 0.0; hit.v = 0.0; hit.inst = -1;
    vec3 inv_d = safe_inverse(d);
    int stack[STACK_SIZE];  // set from the tree depth: one push per binary level, three per wide one
    int sp = 0;
    int node = 0;
    while (true) {
        COUNT_VISIT;
#if WIDE_BVH
        int at = WIDE_BVH_NODE_VEC4S * node;
        vec4 tx0 = (BVH_NODE(at) - o.x) * inv_d.x, tx1 = (BVH_NODE(at + 3) - o.x) * inv_d.x;
        vec4 ty0 = (BVH_NODE(at + 1) - o.y) * inv_d.y, ty1 = (BVH_NODE(at + 4) - o.y) * inv_d.y;
        vec4 tz0 = (BVH_NODE(at + 2) - o.z) * inv_d.z, tz1 = (BVH_NODE(at + 5) - o.z) * inv_d.z;
        ivec4 code = floatBitsToInt(BVH_NODE(at + 6));
        vec4 t_near = max(max(min(tx0, tx1), min(ty0, ty1)), max(min(tz0, tz1), vec4(0.0)));
        vec4 t_far = min(min(max(tx0, tx1), max(ty0, ty1)), min(max(tz0, tz1), vec4(hit.t)));
        bvec4 met = lessThanEqual(t_near, t_far);
        if (met.x && code.x < 0 && t_near.x <= hit.t) intersect_leaf(code.x, o, d, skip_tri, hit);
        if (met.y && code.y < 0 && t_near.y <= hit.t) intersect_leaf(code.y, o, d, skip_tri, hit);
        if (met.z && code.z < 0 && t_near.z <= hit.t) intersect_leaf(code.z, o, d, skip_tri, hit);
        if (met.w && code.w < 0 && t_near.w <= hit.t) intersect_leaf(code.w, o, d, skip_tri, hit);
        bvec4 go = bvec4(uvec4(met) & uvec4(greaterThan(code, ivec4(0))) & uvec4(lessThanEqual(t_near, vec4(hit.t))));
        float t0 = go.x ? t_near.x : 3.4e38, t1 = go.y ? t_near.y : 3.4e38;
        float t2 = go.z ? t_near.z : 3.4e38, t3 = go.w ? t_near.w : 3.4e38;
        int c0 = go.x ? code.x : 0, c1 = go.y ? code.y : 0, c2 = go.z ? code.z : 0, c3 = go.w ? code.w : 0;
        WIDE_EXCHANGE(t0, c0, t1, c1); WIDE_EXCHANGE(t2, c2, t3, c3); WIDE_EXCHANGE(t0, c0, t2, c2);
        WIDE_EXCHANGE(t1, c1, t3, c3); WIDE_EXCHANGE(t1, c1, t2, c2);
        if (c3 != 0) stack[sp++] = c3;
        if (c2 != 0) stack[sp++] = c2;
        if (c1 != 0) stack[sp++] = c1;
        if (c0 != 0) {
            node = c0;
        } else {
            if (sp == 0) break;
            node = stack[--sp];
        }
#else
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
        BVH_NEXT(hl, hr, tl, tr, left, right, node, stack, sp);
#endif
    }
    return hit;
}

Hit trace_closest(vec3 o, vec3 d, int skip_tri) { return trace_nearer(o, d, skip_tri, 3.0e38); }
