/* SplitMix64 + Box-Muller; see noise.h. Compile without -ffast-math and with
 * -ffp-contract=off so that every operation rounds as in Python. */
#include "noise.h"

#include <math.h>

#define PI_DOUBLE 3.141592653589793

uint64_t noise_splitmix64(uint64_t z) {
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

double noise_uniform(uint64_t seed, uint64_t k, uint64_t j) {
    uint64_t z = noise_splitmix64(noise_splitmix64(seed) ^ (2u * k + j));
    return ((double)(z >> 11) + 0.5) * 1.1102230246251565e-16; /* 2^-53 */
}

double noise_normal(uint64_t seed, uint64_t k) {
    double u1 = noise_uniform(seed, k, 0), u2 = noise_uniform(seed, k, 1);
    return sqrt(-2.0 * log(u1)) * cos(2.0 * PI_DOUBLE * u2);
}
