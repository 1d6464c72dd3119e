#include "core/plane_codec.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace svx {
namespace {

uint32_t quantise_clamped(float value, uint32_t levels, bool round_up) {
  const float half = float(levels - 1) * 0.5f;
  const float scaled = std::clamp(value, -1.0f, 1.0f) * half + half;
  const float q = round_up ? std::ceil(scaled) : std::floor(scaled);
  return uint32_t(std::clamp(q, 0.0f, float(levels - 1)));
}

uint32_t nearest_code(float value, uint32_t levels) {
  const float half = float(levels - 1) * 0.5f;
  const float scaled = std::clamp(value, -1.0f, 1.0f) * half + half;
  return uint32_t(std::clamp(std::nearbyint(scaled), 0.0f, float(levels - 1)));
}

// Octahedral projection of a direction onto the square [-1, 1]².
std::array<float, 2> octahedral(float x, float y, float z) {
  const float l1 = std::fabs(x) + std::fabs(y) + std::fabs(z);
  float u = x / l1, v = y / l1;
  if (z < 0.0f) {
    const float uu = (1.0f - std::fabs(v)) * (u >= 0.0f ? 1.0f : -1.0f);
    const float vv = (1.0f - std::fabs(u)) * (v >= 0.0f ? 1.0f : -1.0f);
    u = uu;
    v = vv;
  }
  return {u, v};
}

struct NormalCode {
  uint32_t u, v;
};

NormalCode best_normal_code(const Plane& p) {
  const auto [u, v] = octahedral(p.nx, p.ny, p.nz);
  NormalCode best{0, 0};
  float best_dot = -2.0f;
  for (int du = 0; du < 2; ++du) {
    for (int dv = 0; dv < 2; ++dv) {
      const uint32_t cu = quantise_clamped(u, kNormalLevels, du == 1);
      const uint32_t cv = quantise_clamped(v, kNormalLevels, dv == 1);
      const Plane decoded = decode_plane(pack_plane_code(cu, cv, 0));
      const float dot = decoded.nx * p.nx + decoded.ny * p.ny + decoded.nz * p.nz;
      if (dot > best_dot) {
        best_dot = dot;
        best = {cu, cv};
      }
    }
  }
  return best;
}

Plane normalised(const Plane& p) {
  const float len = std::sqrt(p.nx * p.nx + p.ny * p.ny + p.nz * p.nz);
  return {p.nx / len, p.ny / len, p.nz / len, p.d / len};
}

}  // namespace

uint32_t encode_plane(const Plane& plane) {
  const Plane p = normalised(plane);
  const NormalCode n = best_normal_code(p);
  const uint32_t w = nearest_code(p.d / kMaxPlaneOffset, kOffsetLevels);
  return pack_plane_code(n.u, n.v, w);
}

uint32_t encode_plane_preserving(const Plane& plane, const float* qs, int count) {
  const Plane p = normalised(plane);
  const uint32_t nearest = encode_plane(p);
  auto misclassified = [&](uint32_t code) {
    const Plane q = decode_plane(code);
    int wrong = 0;
    for (int i = 0; i < count; ++i) {
      const float* s = qs + 3 * i;
      const bool exact = p.signed_distance(s[0], s[1], s[2]) > 0.0f;
      const bool coded = q.signed_distance(s[0], s[1], s[2]) > 0.0f;
      wrong += exact != coded ? 1 : 0;
    }
    return wrong;
  };
  if (misclassified(nearest) == 0) return nearest;

  // Rare: a sample lies within kClassificationBound of the plane. For each neighbouring normal
  // code (closest direction first) the offsets that keep every sample on its side form an
  // interval (lower, upper]: F samples need d > −n'·q, B samples d ≤ −n'·q. Take the offset
  // code nearest the exact d inside it. Fixed order, so the result is deterministic.
  const int u0 = int(nearest & 0x3FFu), v0 = int((nearest >> 10) & 0x3FFu);
  struct Candidate {
    uint32_t u, v;
    float dot;
  };
  std::array<Candidate, 9> candidates;
  int n_candidates = 0;
  for (int dv = -1; dv <= 1; ++dv) {
    for (int du = -1; du <= 1; ++du) {
      const int u = u0 + du, v = v0 + dv;
      if (u < 0 || v < 0 || u >= int(kNormalLevels) || v >= int(kNormalLevels)) continue;
      const Plane n = decode_plane(pack_plane_code(uint32_t(u), uint32_t(v), 0));
      candidates[n_candidates++] = {uint32_t(u), uint32_t(v),
                                    n.nx * p.nx + n.ny * p.ny + n.nz * p.nz};
    }
  }
  std::stable_sort(candidates.begin(), candidates.begin() + n_candidates,
                   [](const Candidate& a, const Candidate& b) { return a.dot > b.dot; });
  const float half = float(kOffsetLevels - 1) * 0.5f;
  uint32_t best = nearest;
  int best_wrong = misclassified(nearest);
  for (int c = 0; c < n_candidates; ++c) {
    const Plane n = decode_plane(pack_plane_code(candidates[c].u, candidates[c].v, 0));
    float lower = -2.0f, upper = 2.0f;
    for (int i = 0; i < count; ++i) {
      const float* s = qs + 3 * i;
      const float t = -(n.nx * s[0] + n.ny * s[1] + n.nz * s[2]);
      if (p.signed_distance(s[0], s[1], s[2]) > 0.0f) {
        lower = std::max(lower, t);
      } else {
        upper = std::min(upper, t);
      }
    }
    if (!(lower < upper)) continue;
    // Nearest offset code to the exact d, then step into the interval; verify by evaluation
    // because the decoded offset is rounded to float.
    const float target = std::clamp(p.d, std::nextafter(lower, 2.0f), upper);
    const int w_target =
        int(std::nearbyint(std::clamp(target / kMaxPlaneOffset, -1.0f, 1.0f) * half + half));
    for (int step = 0; step <= 4; ++step) {
      for (int sign : {1, -1}) {
        const int w = w_target + sign * step;
        if (w < 0 || w >= int(kOffsetLevels)) continue;
        const uint32_t code = pack_plane_code(candidates[c].u, candidates[c].v, uint32_t(w));
        const int wrong = misclassified(code);
        if (wrong == 0) return code;
        if (wrong < best_wrong) {
          best_wrong = wrong;
          best = code;
        }
      }
    }
  }
  return best;
}

}  // namespace svx
