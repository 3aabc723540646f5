// Two-level closest-hit traversal for scenes with instances (gpu/instancing.py): a top-level BVH
// over instance boxes whose leaves hold instance records; each instance's ray is taken into its
// prototype's frame (o' = M⁻¹(o - t), d' = M⁻¹ d, not renormalised, so hit distances stay in
// world units) and its prototype's BVH is traversed with node and triangle bases. Instance record
// = 8 vec4: inverse rows (3), forward rows (3), (node base, triangle base, object slot or -1,
// face base or ~0) as int bits, (sign of det M, -, -, -).

#ifndef TOP_STACK_SIZE
#define TOP_STACK_SIZE 64
#endif

#ifndef GF_CONTRACT
#error the GPU contract (gpu/contract.py) is missing: assemble with gpu/shader_source.py
#endif
layout(std430, binding = BINDING_INSTANCES) readonly buffer Instances { vec4 instances[]; };

// Stack entries besides node indices (>= 0): an instance still to enter (-2 - instance), and the
// mark that ends an instance's bottom-level walk (-1).
#define EXIT_INSTANCE (-1)
#define INSTANCE_ENTRY(i) (-2 - (i))

// One loop walks both levels: a top-level leaf pushes its instances; popping one takes the ray
// into the instance's frame and walks its prototype's nodes (at its node and triangle bases) until
// the exit mark comes off the stack. Every turn is one node visit of either level, so the 8 lanes
// of a llvmpipe vector (or a GPU warp) stay busy when some are between instances and others inside
// one (a nested loop per instance made the lanes wait for each other: PERFORMANCE.md).
Hit trace_nearer_instanced(vec3 o, vec3 d, int skip_tri, int skip_inst, float t_max) {
    Hit hit; hit.t = t_max; hit.tri = -1; hit.u = 0.0; hit.v = 0.0; hit.inst = -1;
    vec3 inv_world = safe_inverse(d);
    vec3 ro = o, rd = d, rinv = inv_world;     // the ray in the frame of the level walked now
    int node_base = 0, tri_base = 0, inst = -1, skip = -1;
    int stack[TOP_STACK_SIZE + 2 * 8 + 2 + STACK_SIZE];  // see the top-level leaf case below
    int sp = 0;
    int node = 0;
    while (true) {
        if (node == EXIT_INSTANCE) {
            ro = o; rd = d; rinv = inv_world; node_base = 0; tri_base = 0; inst = -1;
            if (sp == 0) break;
            node = stack[--sp];
            continue;
        }
        if (node < 0) {  // enter an instance: o' = M^-1 (o - t), d' = M^-1 d (not renormalised)
            inst = -2 - node;
            int at = INSTANCE_VEC4S * inst;
            vec4 r0 = instances[at], r1 = instances[at + 1], r2 = instances[at + 2];
            ivec4 bases = floatBitsToInt(instances[at + 6]);
            ro = vec3(dot(r0.xyz, o) + r0.w, dot(r1.xyz, o) + r1.w, dot(r2.xyz, o) + r2.w);
            rd = vec3(dot(r0.xyz, d), dot(r1.xyz, d), dot(r2.xyz, d));
            rinv = safe_inverse(rd);
            node_base = bases.x;
            tri_base = bases.y;
            skip = inst == skip_inst ? skip_tri : -1;
            stack[sp++] = EXIT_INSTANCE;
            node = 0;
        }
        COUNT_VISIT;
        int at = BVH_NODE_VEC4S * (node_base + node);
        vec4 a = BVH_NODE(at), b = BVH_NODE(at + 1), c = BVH_NODE(at + 2), e = BVH_NODE(at + 3);
        int left = floatBitsToInt(a.w), right = floatBitsToInt(b.w);
        float tl, tr;
        bool hl = slab(a.xyz, b.xyz, ro, rinv, hit.t, tl);
        bool hr = slab(c.xyz, e.xyz, ro, rinv, hit.t, tr);
        if (inst < 0 && ((hl && left < 0) || (hr && right < 0))) {
            // Top level, a leaf met: its inner sibling (if met) goes on the stack first, then the
            // leaves' instances above it (the nearer leaf's on top), and the walk pops them. So
            // every instance pushed here is entered before the walk visits another top-level
            // node: at most 16 entries wait at a time, and the stack holds the top-level path,
            // those, the exit mark and one prototype's path.
            bool near_left = tl <= tr;
            if (hl && left >= 0) stack[sp++] = left;
            if (hr && right >= 0) stack[sp++] = right;
            for (int side = 0; side < 2; ++side) {
                bool take_left = (side == 0) != near_left;   // the farther leaf first
                int code = take_left ? left : right;
                if (!(take_left ? hl : hr) || code >= 0) continue;
                int cc = ~code;
                for (int i = (cc >> 3) + (cc & 7); i >= (cc >> 3); --i) stack[sp++] = INSTANCE_ENTRY(i);
            }
            hl = false;
            hr = false;
        } else if (inst >= 0) {         // bottom level: a leaf's triangles are tested
            float t_before = hit.t;
            if (hl && left < 0) { intersect_leaf_at(left, tri_base, ro, rd, skip, hit); hl = false; }
            if (hr && right < 0) {
                intersect_leaf_at(right, tri_base, ro, rd, skip, hit);
                hr = false;
                hl = hl && tl <= hit.t;
            }
            if (hit.t < t_before) hit.inst = inst;
        }
        BVH_NEXT(hl, hr, tl, tr, left, right, node, stack, sp);
    }
    return hit;
}

Hit trace_closest_instanced(vec3 o, vec3 d, int skip_tri, int skip_inst) {
    return trace_nearer_instanced(o, d, skip_tri, skip_inst, 3.0e38);
}

// The hit triangle in world coordinates (recentred), its normal (front as the prototype's,
// mirrored instances included), and its tally slots.
void instance_hit_geometry(Hit hit, out vec3 v0, out vec3 e1, out vec3 e2, out vec3 n, out uvec2 info) {
    int at = INSTANCE_VEC4S * hit.inst;
    vec4 f0 = instances[at + 3], f1 = instances[at + 4], f2 = instances[at + 5];
    int tri_at = TRIANGLE_VEC4S * hit.tri;
    vec3 lv0 = TRIANGLE(tri_at).xyz, le1 = TRIANGLE(tri_at + 1).xyz, le2 = TRIANGLE(tri_at + 2).xyz;
    v0 = vec3(dot(f0.xyz, lv0) + f0.w, dot(f1.xyz, lv0) + f1.w, dot(f2.xyz, lv0) + f2.w);
    e1 = vec3(dot(f0.xyz, le1), dot(f1.xyz, le1), dot(f2.xyz, le1));
    e2 = vec3(dot(f0.xyz, le2), dot(f1.xyz, le2), dot(f2.xyz, le2));
    n = normalize(cross(e1, e2)) * instances[at + 7].x;
    uvec4 slots = floatBitsToUint(instances[at + 6]);
    uvec2 local = tri_info[hit.tri];
    if (int(slots.z) < 0) {
        info = local;  // the world prototype: slots per triangle
    } else {
        info = uvec2(slots.z, slots.w == 0xFFFFFFFFu ? 0xFFFFFFFFu : slots.w + local.y);
    }
}
