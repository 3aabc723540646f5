// Directions from a tabulated distribution (photometric candela table, sky radiance): bilinear f
// between nodes, density f sin θ; row and cell by inverse CDF, inside the cell inversion of the
// bilinear part and rejection on sin θ. Same algorithm and data layout as core/direction_table.py
// (DirectionTable.sample, .packed): at ``off``: row CDF (R = n_theta-1), cell CDFs (R × K,
// K = n_phi-1), φ (n_phi, rad), θ (n_theta, rad), values (n_phi × n_theta), sin θ max per row (R).

#ifndef GF_CONTRACT
#error the GPU contract (gpu/contract.py) is missing: assemble with gpu/shader_source.py
#endif
layout(std430, binding = BINDING_DIRECTION_TABLES) readonly buffer TableData { float table_data[]; };

// First index in [lo, lo+n) whose value exceeds u.
uint table_search(uint lo, uint n, float u) {
    uint a = lo, b = lo + n - 1u;
    while (a < b) {
        uint mid = (a + b) >> 1u;
        if (table_data[mid] > u) b = mid; else a = mid + 1u;
    }
    return a - lo;
}

// t with ∫0^t ((1-x)a + xb) dx = u (a+b)/2, written without cancellation.
float linear_inverse(float u, float a, float b) {
    float denom = a + sqrt(max(0.0, a * a * (1.0 - u) + u * b * b));
    return denom > 0.0 ? clamp(u * (a + b) / denom, 0.0, 1.0) : u;
}

// (φ, θ) in radians; ``first`` picks the row and the cell (stratified or random).
vec2 table_sample(uint off, uint n_phi, uint n_theta, vec2 first, inout Rng rng) {
    uint rows = n_theta - 1u, cells = n_phi - 1u;
    uint j = table_search(off, rows, first.x);
    uint k = table_search(off + rows + j * cells, cells, first.y);
    uint phi_at = off + rows + rows * cells, theta_at = phi_at + n_phi, value_at = theta_at + n_theta;
    uint sin_at = value_at + n_phi * n_theta;
    float f00 = table_data[value_at + k * n_theta + j], f01 = table_data[value_at + k * n_theta + j + 1u];
    float f10 = table_data[value_at + (k + 1u) * n_theta + j];
    float f11 = table_data[value_at + (k + 1u) * n_theta + j + 1u];
    float th0 = table_data[theta_at + j], th1 = table_data[theta_at + j + 1u];
    float a0 = 0.5 * (f00 + f10), a1 = 0.5 * (f01 + f11), sin_max = table_data[sin_at + j];
    float t = 0.0;
    for (int tries = 0; tries < 256; ++tries) {  // acceptance >= 1/2 (first row), ~1 elsewhere
        t = linear_inverse(rng_float(rng), a0, a1);
        if (rng_float(rng) * sin_max <= sin(mix(th0, th1, t))) break;
    }
    float s = linear_inverse(rng_float(rng), mix(f00, f01, t), mix(f10, f11, t));
    float phi = mix(table_data[phi_at + k], table_data[phi_at + k + 1u], s);
    return vec2(phi, mix(th0, th1, t));
}
