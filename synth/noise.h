#pragma once
// Counter-based Gaussian noise: the sample of voxel (i, j, k) is a pure function of
// (seed, i, j, k), so any voxel, row or slab is generated independently, in any order, on any
// number of threads, and comes out bit-identical. (A sequential generator would tie every
// value to the traversal order.)
//
// Construction: the four 64-bit words are folded through the splitmix64 finaliser, one per
// step (h = mix(h ^ word)); further mixes of h with a small counter give uniform variates,
// which the polar method turns into one standard normal variate. The only platform dependence is
// the libm implementation of log/sqrt (results are reproducible on one platform).

#include <cmath>
#include <cstdint>

namespace svx::synth {

// The splitmix64 output function (Steele, Lea, Flood 2014): a bijective 64-bit mixer.
constexpr uint64_t splitmix64(uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// A well-mixed 64-bit key for one voxel of one seed.
constexpr uint64_t voxel_hash(uint64_t seed, int64_t i, int64_t j, int64_t k) {
  uint64_t h = splitmix64(seed);
  h = splitmix64(h ^ static_cast<uint64_t>(i));
  h = splitmix64(h ^ static_cast<uint64_t>(j));
  h = splitmix64(h ^ static_cast<uint64_t>(k));
  return h;
}

// A standard normal variate (mean 0, standard deviation 1) for voxel (i, j, k), by
// Marsaglia's polar method: candidate t draws the point (u, v) from hashes 2t+1 and 2t+2 of
// the voxel key and is accepted inside the unit disc (probability pi/4 per candidate). It
// needs no cos(), which made Box-Muller the generator's largest cost. After 64 rejections (a
// probability of about 1e-43) it falls back to Box-Muller so the loop is bounded.
inline double gaussian_noise(uint64_t seed, int64_t i, int64_t j, int64_t k) {
  const uint64_t h = voxel_hash(seed, i, j, k);
  constexpr double kTwoPow53Inv = 1.0 / 9007199254740992.0;
  auto uniform = [&](uint64_t counter) {  // in [0, 1)
    return static_cast<double>(splitmix64(h ^ counter) >> 11) * kTwoPow53Inv;
  };
  for (uint64_t t = 0; t < 64; ++t) {
    const double u = 2.0 * uniform(2 * t + 1) - 1.0;
    const double v = 2.0 * uniform(2 * t + 2) - 1.0;
    const double s = u * u + v * v;
    if (s > 0.0 && s < 1.0) return u * std::sqrt(-2.0 * std::log(s) / s);
  }
  const double u1 = 1.0 - uniform(1);  // (0, 1]: log() stays finite
  constexpr double kTwoPi = 6.283185307179586;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * uniform(2));
}

}  // namespace svx::synth
