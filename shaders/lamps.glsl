// Photon emission. Lamp l = LAMP_STRIDE vec4: (origin, kind), (axis, p0), (u, p1), (v, group),
// (table offset, n_phi, n_theta, -) as int bits, (half extents, -); kind LAMP_<NAME> and stride
// LAMP_VEC4S from gpu/contract.py.
// Spot: p0 = cos outer angle, p1 = cos inner angle (soft edge starts). Sun and rect: origin =
// corner, u and v = edge vectors. Disc: origin = centre, u and v = radius vectors. Point:
// isotropic. Photometric: axis = nadir (γ = 0), u = C0, v = C90 directions; direction from the
// candela table. Sky: origin = centre of the scene box, half extents its size; direction from the
// sky table (axis = down, u = +x, v = +y), origin on the box face the photon enters through.
// Linear: origin = start of the segment, axis = normal, u = the segment, v = binormal; a
// tabulated transverse profile when vec4 4 gives a table (offset, n angles, 1).

#define LAMP_STRIDE uint(LAMP_VEC4S)

#ifndef HAS_SOFT_SPOT
#define HAS_SOFT_SPOT 1
#endif

#ifndef GF_CONTRACT
#error the GPU contract (gpu/contract.py) is missing: assemble with gpu/shader_source.py
#endif
layout(std430, binding = BINDING_LAMPS) readonly buffer Lamps { vec4 lamps[]; };
// Cumulative selection probability per lamp (proportional to power), last entry 1.
layout(std430, binding = BINDING_LAMP_CDF) readonly buffer LampCdf { float lamp_cdf[]; };

const float TWO_PI = 6.283185307179586;

#include "direction_table.glsl"

uint pick_lamp(float u) {
    uint lo = 0u, hi = uint(N_LAMPS) - 1u;
    while (lo < hi) {  // first lamp whose cdf exceeds u
        uint mid = (lo + hi) >> 1u;
        if (lamp_cdf[mid] > u) hi = mid; else lo = mid + 1u;
    }
    return lo;
}

// Unit direction at polar cos_t and azimuth phi about unit axis n (Duff et al. 2017 basis).
vec3 direction_about(vec3 n, float cos_t, float phi) {
    float sign_ = n.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (sign_ + n.z), b = n.x * n.y * a;
    vec3 t = vec3(1.0 + sign_ * n.x * n.x * a, sign_ * b, -sign_ * n.x);
    vec3 s = vec3(b, sign_ + n.y * n.y * a, -n.y);
    float sin_t = sqrt(max(0.0, 1.0 - cos_t * cos_t));
    return normalize(t * (sin_t * cos(phi)) + s * (sin_t * sin(phi)) + n * cos_t);
}

// Cosine-weighted direction about unit n (Malley's method).
vec3 cosine_direction(vec3 n, float u1, float u2) {
    float r = sqrt(u1), phi = TWO_PI * u2;
    float sign_ = n.z >= 0.0 ? 1.0 : -1.0;  // Duff et al. (2017) orthonormal basis
    float a = -1.0 / (sign_ + n.z), b = n.x * n.y * a;
    vec3 t = vec3(1.0 + sign_ * n.x * n.x * a, sign_ * b, -sign_ * n.x);
    vec3 s = vec3(b, sign_ + n.y * n.y * a, -n.y);
    return normalize(t * (r * cos(phi)) + s * (r * sin(phi)) + n * sqrt(max(0.0, 1.0 - u1)));
}

// The point of the disc (centre c, radius vectors u, v) at square point q: Shirley & Chiu (1997)
// concentric map, area-preserving.
vec3 disc_point(vec3 c, vec3 u, vec3 v, vec2 q) {
    float a = 2.0 * q.x - 1.0, b = 2.0 * q.y - 1.0;
    float r, phi;
    if (a == 0.0 && b == 0.0) { r = 0.0; phi = 0.0; }
    else if (abs(a) > abs(b)) { r = a; phi = (TWO_PI / 8.0) * (b / a); }
    else { r = b; phi = TWO_PI / 4.0 - (TWO_PI / 8.0) * (a / b); }
    return c + u * (r * cos(phi)) + v * (r * sin(phi));
}

// A point of a photometric lamp's flat luminous opening (h: half length, half width, kind 1
// rect / 2 ellipse; kind 0: the lamp's centre) from two uniform numbers.
vec3 opening_point(vec3 centre, vec3 u, vec3 v, vec3 h, vec2 r) {
    if (h.z < 0.5) return centre;
    vec2 q = 2.0 * r - 1.0;
    if (h.z > 1.5) {  // uniform on the ellipse: radius sqrt(u), angle uniform
        float rad = sqrt(r.x), phi = TWO_PI * r.y;
        q = vec2(rad * cos(phi), rad * sin(phi));
    }
    return centre + u * (q.x * h.x) + v * (q.y * h.y);
}

// ``first``: the two uniform numbers of the emission's first two dimensions (direction, or place
// on an area or sun lamp): a stratified point (STRATIFIED) or two independent random numbers.
void emit_photon(uint l, vec2 first, inout Rng rng, out vec3 origin, out vec3 dir) {
    vec4 p0 = lamps[LAMP_STRIDE * l], p1 = lamps[LAMP_STRIDE * l + 1u];
    vec4 p2 = lamps[LAMP_STRIDE * l + 2u], p3 = lamps[LAMP_STRIDE * l + 3u];
    int kind = int(p0.w);
    origin = p0.xyz;
    dir = p1.xyz;
#if HAS_POINT
    if (kind == LAMP_POINT) {
        float z = 1.0 - 2.0 * first.x, phi = TWO_PI * first.y;
        float r = sqrt(max(0.0, 1.0 - z * z));
        dir = vec3(r * cos(phi), r * sin(phi), z);
    }
#endif
#if HAS_SPOT
    if (kind == LAMP_SPOT) {
        // Uniform in solid angle inside the cone; soft edge by rejection against the smoothstep profile.
        float cos_t;
        for (int tries = 0; tries < 64; ++tries) {
            cos_t = mix(1.0, p1.w, tries == 0 ? first.x : rng_float(rng));
#if HAS_SOFT_SPOT
            if (cos_t >= p2.w || rng_float(rng) < smoothstep(p1.w, p2.w, cos_t)) break;
#else
            break;
#endif
        }
        float sin_t = sqrt(max(0.0, 1.0 - cos_t * cos_t)), phi = TWO_PI * first.y;
        dir = normalize(p2.xyz * (sin_t * cos(phi)) + p3.xyz * (sin_t * sin(phi)) + p1.xyz * cos_t);
    }
#endif
#if HAS_SUN || HAS_RECT
    if (kind == LAMP_SUN || kind == LAMP_RECT) {
        origin = p0.xyz + p2.xyz * first.x + p3.xyz * first.y;
    }
#endif
#if HAS_DISC
    if (kind == LAMP_DISC) {
        origin = disc_point(p0.xyz, p2.xyz, p3.xyz, first);
    }
#endif
#if HAS_RECT || HAS_DISC
    if (kind == LAMP_RECT || kind == LAMP_DISC) {
        dir = cosine_direction(p1.xyz, rng_float(rng), rng_float(rng));
    }
#endif
#if HAS_PHOTOMETRIC || HAS_SKY
    if (kind == LAMP_PHOTOMETRIC || kind == LAMP_SKY) {
        uvec3 table = floatBitsToUint(lamps[LAMP_STRIDE * l + 4u].xyz);
        vec2 pt = table_sample(table.x, table.y, table.z, first, rng);  // (φ, θ)
        float sin_t = sin(pt.y);
        dir = normalize(p2.xyz * (sin_t * cos(pt.x)) + p3.xyz * (sin_t * sin(pt.x)) + p1.xyz * cos(pt.y));
    }
#endif
#if HAS_PHOTOMETRIC
    if (kind == LAMP_PHOTOMETRIC) {  // a flat luminous opening: (half length, half width, kind 1 rect / 2 disc)
        vec3 h = lamps[LAMP_STRIDE * l + 5u].xyz;
        if (h.z > 0.5) {
            float r1 = rng_float(rng);
            origin = opening_point(p0.xyz, p2.xyz, p3.xyz, h, vec2(r1, rng_float(rng)));
        }
    }
#endif
#if HAS_SKY
    if (kind == LAMP_SKY) {
        // Rays of direction dir that enter the box cross exactly one of its faces facing -dir;
        // face i passes |dir_i| A_i of a unit beam: pick it in proportion, then a point on it.
        vec3 h = lamps[LAMP_STRIDE * l + 5u].xyz;
        vec3 w = abs(dir) * vec3(h.y * h.z, h.x * h.z, h.x * h.y);
        float pick = rng_float(rng) * (w.x + w.y + w.z);
        int axis_ = pick < w.x ? 0 : (pick < w.x + w.y ? 1 : 2);
        vec3 q = vec3(2.0 * rng_float(rng) - 1.0, 2.0 * rng_float(rng) - 1.0, 2.0 * rng_float(rng) - 1.0);
        q[axis_] = dir[axis_] < 0.0 ? 1.0 : -1.0;
        origin = p0.xyz + q * h - dir * (1e-3 * max(max(h.x, h.y), h.z));
    }
#endif
#if HAS_LINEAR
    if (kind == LAMP_LINEAR) {
        // I(ψ, λ) = I⊥(ψ) cos λ (core/light/linear_lamp.py): a uniform point of the segment; ψ from
        // I⊥ (cosine: sin ψ uniform on [-1, 1]; a table: cell by its CDF, then the linear inverse);
        // s = sin λ, density √(1 - s²), as the x of a uniform point of the unit disc.
        origin = p0.xyz + p2.xyz * first.x;
        uvec3 table = floatBitsToUint(lamps[LAMP_STRIDE * l + 4u].xyz);
        float sin_p, cos_p;
        if (table.y > 0u) {  // at table.x: cell CDF (n - 1), angles (n, rad), values (n)
            uint cells = table.y - 1u, angle_at = table.x + cells, value_at = angle_at + table.y;
            uint j = table_search(table.x, cells, first.y);
            float t = linear_inverse(rng_float(rng), table_data[value_at + j], table_data[value_at + j + 1u]);
            float psi = mix(table_data[angle_at + j], table_data[angle_at + j + 1u], t);
            sin_p = sin(psi);
            cos_p = cos(psi);
        } else {
            sin_p = 2.0 * first.y - 1.0;
            cos_p = sqrt(max(0.0, 1.0 - sin_p * sin_p));
        }
        float s = sqrt(rng_float(rng)) * cos(TWO_PI * rng_float(rng)), c = sqrt(max(0.0, 1.0 - s * s));
        dir = normalize(normalize(p2.xyz) * s + (p1.xyz * cos_p + p3.xyz * sin_p) * c);
    }
#endif
}
