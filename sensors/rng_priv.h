/*
 * rng_priv.h - the noise streams of the sensors: splitmix64 on one 64-bit state
 * per sensor, uniform and Gaussian draws in a fixed order. The same seed
 * gives the same draws on every machine and thread count.
 */
#ifndef MARIE_SENSORS_RNG_H
#define MARIE_SENSORS_RNG_H

#include <math.h>
#include <stdint.h>

/* Next 64 random bits of the stream at *state (splitmix64, Steele et al. 2014). */
static inline uint64_t sensors_rng_next(uint64_t *state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15u);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
    return z ^ (z >> 31);
}

/* Uniform in (0, 1]: never 0, so that log() is safe. */
static inline double sensors_rng_uniform(uint64_t *state)
{
    return (double)((sensors_rng_next(state) >> 11) + 1) * 0x1.0p-53;
}

/* Two independent standard normal draws (Box-Muller, cosine first). */
static inline void sensors_rng_gauss2(uint64_t *state, double *a, double *b)
{
    double r = sqrt(-2.0 * log(sensors_rng_uniform(state)));
    double phi = 6.283185307179586 * sensors_rng_uniform(state);
    *a = r * cos(phi);
    *b = r * sin(phi);
}

/* One standard normal draw (the cosine half of a Box-Muller pair). */
static inline double sensors_rng_gauss(uint64_t *state)
{
    double a, b;
    sensors_rng_gauss2(state, &a, &b);
    return a;
}

/*
 * The starting state of the stream of sensor `sensor` on robot `robot` for
 * a simulation seed: mixed so that neighbouring seeds and indices give
 * unrelated streams.
 */
static inline uint64_t sensors_rng_seed(uint64_t seed, int robot, int sensor)
{
    uint64_t s = seed;
    uint64_t a = sensors_rng_next(&s);
    s = a ^ ((uint64_t)(uint32_t)robot << 32 | (uint32_t)sensor);
    return sensors_rng_next(&s);
}

#endif
