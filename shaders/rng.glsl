// Random numbers: PCG32 (O'Neill 2014, "PCG: A Family of Simple Fast Space-Efficient Statistically
// Good Algorithms for Random Number Generation"), one stream per photon (state and increment hashed from seed and photon index g) so that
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

// SplitMix64 finaliser (Steele, Lea & Flood 2014): decorrelates neighbouring photon indices.
uint64_t splitmix64(uint64_t x) {
    uint64_t z = x + 0x9E3779B97F4A7C15UL;
    z = (z ^ (z >> 30u)) * 0xBF58476D1CE4E5B9UL;
    z = (z ^ (z >> 27u)) * 0x94D049BB133111EBUL;
    return z ^ (z >> 31u);
}

Rng rng_for_photon(uint64_t seed, uint64_t photon) {
    Rng r;
    r.state = splitmix64(seed ^ splitmix64(photon));
    r.inc = (splitmix64(photon ^ 0xD1B54A32D192ED03UL) << 1u) | 1UL;
    rng_next(r);
    return r;
}

#ifndef STRATIFIED
#define STRATIFIED 0
#endif

// Owen's nested uniform scramble of a 32-bit binary fraction (Owen 1995), by the hash-based
// Laine-Karras permutation with Burley's constants (Burley 2020, "Practical Hash-based Owen
// Scrambling", JCGT 9(4)): in bit-reversed order, adding the seed and XOR-ing with even multiples
// changes each digit by the digits above it only, so every elementary interval is permuted on
// its own, as Owen's scramble requires.
uint owen_scramble(uint v, uint seed) {
    uint x = bitfieldReverse(v) + seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return bitfieldReverse(x);
}

// Point k of the two-dimensional Sobol' sequence (a (0,2)-sequence: every 2^m consecutive points
// from a multiple of 2^m stratify the square into 2^m cells of every shape), Owen-scrambled with
// the batch's ``key``: each point is uniform, so estimates stay unbiased, and a new key per batch
// keeps batches independent for the error bars. A random digital shift (XOR with the key), used
// before, moves the whole net rigidly: the faces' errors in a batch then move together and the
// batch estimates scatter with heavy tails (a face 6.4 standard errors off in 30 seeds of the
// point lamp over a black plane); the nested scramble randomises each elementary interval apart
// (that sweep: chi-square over 128 faces 135 ± 20 against 146 ± 67, largest |z| 4.5 against 6.4)
// at the same accuracy (per-face errors 0.32× plain Monte Carlo's against 0.33×). Dimension 2
// uses the generator v1 = 2^31, v(i+1) = v(i) ^ (v(i) >> 1).
vec2 sobol2(uint k, uvec2 key) {
    uint x = bitfieldReverse(k);
    uint y = 0u, v = 0x80000000u;
    for (uint i = k; i != 0u; i >>= 1u) {
        if ((i & 1u) != 0u) y ^= v;
        v ^= v >> 1u;
    }
    x = owen_scramble(x, key.x);
    y = owen_scramble(y, key.y);
    return vec2(float(x >> 8u), float(y >> 8u)) * (1.0 / 16777216.0);
}
