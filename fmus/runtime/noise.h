/* Counter-based Gaussian noise, the C twin of cosim/lumped/noise.py (docs/lumped-model.md):
 * sample k of seed s is the same double in C and Python. */
#ifndef SELFSENSE_NOISE_H
#define SELFSENSE_NOISE_H

#include <stdint.h>

uint64_t noise_splitmix64(uint64_t z);
/* uniform in (0, 1) for seed, sample k and stream j */
double noise_uniform(uint64_t seed, uint64_t k, uint64_t j);
/* standard normal sample k of seed (Box-Muller of streams 0 and 1) */
double noise_normal(uint64_t seed, uint64_t k);

#endif
