/* cs_rng.h - the one small random generator of cranesim (splitmix64): the
 * same seed gives the same numbers on every machine and compiler. */
#ifndef CS_RNG_H
#define CS_RNG_H

#include <math.h>

#include "cs_math.h"

/* the next 64 random bits; *s is the state */
static inline unsigned long long cs_rng_next(unsigned long long *s) {
  unsigned long long z = (*s += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/* uniform in (0, 1) */
static inline double cs_rng_uniform(unsigned long long *s) {
  return ((double)(cs_rng_next(s) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

/* standard normal (Box-Muller) */
static inline double cs_rng_gauss(unsigned long long *s) {
  double u = cs_rng_uniform(s), v = cs_rng_uniform(s);
  return sqrt(-2.0 * log(u)) * cos(2.0 * CS_PI * v);
}

/* perm = a random permutation of 0 .. n-1 (Fisher-Yates from the top) */
static inline void cs_rng_shuffle(int *perm, int n, unsigned long long *s) {
  for (int i = 0; i < n; i++) perm[i] = i;
  for (int i = n - 1; i > 0; i--) {
    int j = (int)(cs_rng_next(s) % (unsigned long long)(i + 1)), t = perm[i];
    perm[i] = perm[j];
    perm[j] = t;
  }
}

#endif
