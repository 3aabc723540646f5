// Random numbers: PCG32 (O'Neill 2014, "PCG: A Family of Simple Fast Space-Efficient Statistically
// Good Algorithms for Random Number Generation"), one stream per photon (increment = 2g+1) so that
// photon g's numbers depend only on (seed, g): results do not depend on batch or workgroup layout.

struct Rng { uint64_t state; uint64_t inc; };

uint rng_next(inout Rng r) {
    uint64_t old = r.state;
    r.state = old * 6364136223846793005UL + r.inc;
    uint xorshifted = uint(((old >> 18u) ^ old) >> 27u);
    uint rot = uint(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
}

// Uniform in [0, 1): 24 random bits, exactly representable.
float rng_float(inout Rng r) { return float(rng_next(r) >> 8u) * (1.0 / 16777216.0); }

Rng rng_for_photon(uint64_t seed, uint64_t photon) {
    Rng r;
    r.state = 0UL;
    r.inc = (photon << 1u) | 1UL;
    rng_next(r);
    r.state += seed ^ (photon * 0x9E3779B97F4A7C15UL);
    rng_next(r);
    return r;
}
