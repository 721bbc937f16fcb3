#include "render/sss.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <gtest/gtest.h>

namespace mien::render {
namespace {

// The boundary z = 0 of a semi-infinite medium below it (index-matched).
std::optional<float> half_space(glm::vec3 o, glm::vec3 d, float t_max) {
  if (d.z <= 0.f) return std::nullopt;
  const float t = -o.z / d.z;
  return t < t_max ? std::optional<float>(t) : std::nullopt;
}

// A medium with skin's ordering of the channels: red scatters most and travels farthest.
Medium skin_like() {
  Medium m;
  m.sigma_t = {0.77f, 1.05f, 1.49f};
  m.albedo = {0.99f, 0.93f, 0.85f};
  return m;
}

// A semi-infinite medium below z = 0, entered at the origin straight down (collimated, normal
// incidence, index-matched boundary).
glm::vec3 mean_exit_weight(const Medium& m, int walks, int max_steps, double* exit_fraction,
                           float guide = 0.f) {
  glm::dvec3 sum(0.0);
  int exited = 0;
  for (int i = 0; i < walks; ++i) {
    Rng rng(hash_words(1234, static_cast<std::uint64_t>(i)));
    const WalkResult r = random_walk(m, glm::vec3(0.f), glm::vec3(0.f, 0.f, -1.f), rng, max_steps, half_space,
                                      WalkGuide{glm::vec3(0.f, 0.f, 1.f), guide});
    if (r.exited) {
      ++exited;
      sum += glm::dvec3(r.weight);
      EXPECT_NEAR(r.position.z, 0.f, 1e-3f);
      EXPECT_GT(r.direction.z, 0.f);
    }
  }
  *exit_fraction = static_cast<double>(exited) / walks;
  return glm::vec3(sum / static_cast<double>(walks));
}

// Chandrasekhar's H-function for isotropic scattering with single-scattering albedo w, solved
// by fixed-point iteration on Gauss-Legendre nodes; returns H(mu).
double chandrasekhar_h(double w, double mu) {
  const int n = 48;
  std::vector<double> x(n), wt(n), h(n, 1.0);
  for (int i = 0; i < n; ++i) {  // Gauss-Legendre on [0,1] via Newton on P_n
    double z = std::cos(3.14159265358979 * (i + 0.75) / (n + 0.5)), dp = 0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = z;
      for (int k = 2; k <= n; ++k) { const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k; p0 = p1; p1 = p2; }
      dp = n * (z * p1 - p0) / (z * z - 1);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-15) break;
    }
    x[static_cast<size_t>(i)] = 0.5 * (1 - z);
    wt[static_cast<size_t>(i)] = 1.0 / ((1 - z * z) * dp * dp);  // 2/((1-z^2)dp^2) halved for [0,1]
  }
  auto integral = [&](double m) {
    double s = 0;
    for (int j = 0; j < n; ++j) s += wt[static_cast<size_t>(j)] * h[static_cast<size_t>(j)] / (m + x[static_cast<size_t>(j)]);
    return s;
  };
  for (int it = 0; it < 500; ++it) {
    std::vector<double> next(n);
    for (int i = 0; i < n; ++i) next[static_cast<size_t>(i)] = 1.0 / (1.0 - 0.5 * w * x[static_cast<size_t>(i)] * integral(x[static_cast<size_t>(i)]));
    h = next;
  }
  return 1.0 / (1.0 - 0.5 * w * mu * integral(mu));
}

TEST(RandomWalk, NonAbsorbingMediumConservesEnergy) {
  Medium m;
  m.sigma_t = {0.8f, 1.1f, 1.5f};  // different per channel: spectral MIS must stay unbiased
  m.albedo = {1.f, 1.f, 1.f};
  for (float guide : {0.f, 0.5f}) {
    double exited = 0;
    const glm::vec3 w = mean_exit_weight(m, 6000, 100000, &exited, guide);
    EXPECT_GT(exited, 0.99);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(w[c], 1.f, 0.03f) << "channel " << c << " guide " << guide;
  }
}

TEST(RandomWalk, AbsorbingHalfSpaceMatchesChandrasekhar) {
  // Total diffuse reflectance of a half-space lit at normal incidence: 1 - H(1) sqrt(1 - w).
  // Classic and Dwivedi-guided walks must both match it.
  for (float guide : {0.f, 0.75f})
    for (float w : {0.5f, 0.9f, 0.99f}) {
      Medium m;
      m.sigma_t = glm::vec3(1.f);
      m.albedo = glm::vec3(w);
      double exited = 0;
      const glm::vec3 r = mean_exit_weight(m, 20000, 100000, &exited, guide);
      const double expected = 1.0 - chandrasekhar_h(w, 1.0) * std::sqrt(1.0 - w);
      EXPECT_NEAR(r.x, expected, 0.015) << "albedo " << w << " guide " << guide;
      EXPECT_NEAR(r.y, expected, 0.015);
    }
}

TEST(RandomWalk, PureAbsorberTransmitsBeerLambert) {
  // No scattering: a slab of thickness 2 mm seen straight through loses exp(-sigma_a * 2).
  Medium m;
  m.sigma_t = {0.3f, 0.6f, 1.2f};
  m.albedo = glm::vec3(0.f);
  auto slab = [](glm::vec3 o, glm::vec3 d, float t_max) -> std::optional<float> {
    const float t = (d.z < 0.f ? (-2.f - o.z) : -o.z) / d.z;
    return t < t_max ? std::optional<float>(t) : std::nullopt;
  };
  glm::dvec3 sum(0.0);
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    Rng rng(hash_words(99, static_cast<std::uint64_t>(i)));
    const WalkResult r = random_walk(m, glm::vec3(0.f), glm::vec3(0.f, 0.f, -1.f), rng, 16, slab);
    if (r.exited) sum += glm::dvec3(r.weight);
  }
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(sum[c] / n, std::exp(-2.0 * m.sigma_t[c]), 0.01) << c;
}

TEST(RandomWalk, MixedChannelsWithGuidingMatchEachChannelAlone) {
  // Spectral MIS: a three-channel walk equals three one-channel walks.
  Medium mixed;
  mixed.sigma_t = {0.77f, 1.05f, 1.49f};
  mixed.albedo = {0.95f, 0.7f, 0.5f};
  double exited = 0;
  const glm::vec3 r = mean_exit_weight(mixed, 30000, 100000, &exited, 0.75f);
  for (int c = 0; c < 3; ++c) {
    Medium one;
    one.sigma_t = glm::vec3(mixed.sigma_t[c]);
    one.albedo = glm::vec3(mixed.albedo[c]);
    const double expected = 1.0 - chandrasekhar_h(mixed.albedo[c], 1.0) * std::sqrt(1.0 - mixed.albedo[c]);
    EXPECT_NEAR(r[c], expected, 0.02) << "channel " << c;
  }
}

TEST(RandomWalk, RotatedFirstStepsStayUnbiasedAndCutChromaNoise) {
  // Walk splitting (render/integrator.cpp): three walks share one stratified first-step value,
  // rotated by k/3, so each channel leads one of them. Each walk alone is still an ordinary
  // walk (the mean matches the analytic albedo), and the three-walk average's colour (R - B)
  // varies less than with three independent walks.
  const Medium m = skin_like();
  const int groups = 6000;
  double rotated_var = 0;
  for (bool rotated : {true, false}) {
    glm::dvec3 sum(0.0);
    double chroma_sum = 0, chroma_sq = 0;
    for (int g = 0; g < groups; ++g) {
      const float u0 = (static_cast<float>(g) + 0.5f) / groups;  // stratified across groups
      const float u1 = static_cast<float>(hash_words(7, static_cast<std::uint64_t>(g)) >> 40) / 16777216.f;
      glm::dvec3 group(0.0);
      for (int k = 0; k < 3; ++k) {
        Rng rng(hash_words(4321, static_cast<std::uint64_t>(g), static_cast<std::uint64_t>(k)));
        float first[2] = {std::fmod(u0 + k / 3.f, 1.f), std::fmod(u1 + k * r2::kY, 1.f)};
        if (!rotated) first[0] = rng.next_float(), first[1] = rng.next_float();
        const WalkResult r = random_walk(m, glm::vec3(0.f), glm::vec3(0.f, 0.f, -1.f), rng, 100000,
                                         half_space, WalkGuide{glm::vec3(0.f, 0.f, 1.f), 0.75f}, first);
        if (r.exited) group += glm::dvec3(r.weight) / 3.0;
      }
      sum += group;
      chroma_sum += group.x - group.z;
      chroma_sq += (group.x - group.z) * (group.x - group.z);
    }
    const double var = chroma_sq / groups - std::pow(chroma_sum / groups, 2.0);
    for (int c = 0; c < 3; ++c) {
      const double expected = 1.0 - chandrasekhar_h(m.albedo[c], 1.0) * std::sqrt(1.0 - m.albedo[c]);
      EXPECT_NEAR(sum[c] / groups, expected, 0.015) << "channel " << c << " rotated " << rotated;
    }
    if (rotated) rotated_var = var;
    else EXPECT_LT(rotated_var, 0.9 * var) << "independent " << var;
  }
}

TEST(RandomWalk, PathWeightLeadsTheChannelsAndKeepsTheMean) {
  // A path that a first walk left red-heavy enters skin again. Drawing the hero channels by the
  // path's weight times the walk's throughput keeps the mean of the product the path carries
  // and lowers its second moment (the heavy tail of skin lit by other skin).
  const Medium m = skin_like();
  const glm::vec3 beta(2.4f, 0.4f, 0.2f);
  const int n = 40000;
  double second[2] = {0, 0};
  for (int led = 0; led < 2; ++led) {
    glm::dvec3 sum(0.0);
    for (int i = 0; i < n; ++i) {
      Rng rng(hash_words(2468, static_cast<std::uint64_t>(i)));
      const WalkResult r = random_walk(m, glm::vec3(0.f), glm::vec3(0.f, 0.f, -1.f), rng, 100000, half_space,
                                       WalkGuide{glm::vec3(0.f, 0.f, 1.f), 0.75f}, nullptr,
                                       led ? beta : glm::vec3(1.f));
      if (!r.exited) continue;
      const glm::dvec3 carried = glm::dvec3(beta) * glm::dvec3(r.weight);
      sum += carried;
      const double lum = carried.x + carried.y + carried.z;
      second[led] += lum * lum / n;
    }
    for (int c = 0; c < 3; ++c) {
      const double expected = beta[c] * (1.0 - chandrasekhar_h(m.albedo[c], 1.0) * std::sqrt(1.0 - m.albedo[c]));
      EXPECT_NEAR(sum[c] / n, expected, 0.02 * beta[c] + 0.004) << "channel " << c << " led by the path " << led;
    }
  }
  EXPECT_LT(second[1], 0.85 * second[0]) << "by the walk alone " << second[0];
}

TEST(RandomWalk, AChannelThePathDoesNotCarryIsNotWalked) {
  // A path off a pure-cyan surface carries no red: the walk returns no red weight (nothing that
  // the caller's 0 could turn into NaN), keeps green and blue bounded and unbiased.
  Medium m;
  m.sigma_t = {0.3f, 1.05f, 1.49f};  // red travels far
  m.albedo = {0.999f, 0.93f, 0.85f};
  const int n = 40000;
  glm::dvec3 sum(0.0);
  float most = 0.f;
  for (int i = 0; i < n; ++i) {
    Rng rng(hash_words(1357, static_cast<std::uint64_t>(i)));
    const WalkResult r = random_walk(m, glm::vec3(0.f), glm::vec3(0.f, 0.f, -1.f), rng, 100000, half_space,
                                     WalkGuide{glm::vec3(0.f, 0.f, 1.f), 0.75f}, nullptr,
                                     glm::vec3(0.f, 0.5f, 0.25f));
    if (!r.exited) continue;
    EXPECT_EQ(r.weight.x, 0.f);
    most = std::max(most, std::max(r.weight.y, r.weight.z));
    sum += glm::dvec3(r.weight);
  }
  EXPECT_TRUE(std::isfinite(most));
  EXPECT_LT(most, 12.f);
  for (int c = 1; c < 3; ++c) {
    const double expected = 1.0 - chandrasekhar_h(m.albedo[c], 1.0) * std::sqrt(1.0 - m.albedo[c]);
    EXPECT_NEAR(sum[c] / n, expected, 0.02) << "channel " << c;
  }
}

TEST(RandomWalk, DwivediEigenvalue) {
  // Known values of nu0 (Case & Zweifel): albedo 0.5 -> 1.0440, 0.9 -> 1.9032, 0.99 -> 5.797.
  EXPECT_NEAR(dwivedi_nu0(0.5f), 1.0440f, 0.003f);
  EXPECT_NEAR(dwivedi_nu0(0.9f), 1.9032f, 0.01f);
  EXPECT_NEAR(dwivedi_nu0(0.99f), 5.797f, 0.05f);
}

TEST(RandomWalk, AlbedoInversionRoundTripsTheEnds) {
  const Medium m = medium_from_albedo({0.f, 0.5f, 0.999f}, {2.f, 1.f, 0.5f});
  EXPECT_NEAR(m.albedo.x, 0.f, 1e-4f);
  EXPECT_GT(m.albedo.y, 0.8f);
  EXPECT_LT(m.albedo.y, 0.95f);
  EXPECT_GT(m.albedo.z, 0.999f);
  EXPECT_FLOAT_EQ(m.sigma_t.x, 0.5f);
  EXPECT_FLOAT_EQ(m.sigma_t.z, 2.f);
}

}  // namespace
}  // namespace mien::render

namespace mien::render {
namespace {

// Walks entering the top of a skin sphere (8 mm radius; skin's multiple-scattering albedo and
// mean free paths), counted where they leave its far (lower) half: light carried through the
// tissue into a shadowed region, the transport behind the red fireflies.
struct ShadowStats {
  double mean = 0, max = 0, tail_share = 0;
};
ShadowStats shadowed_transport(int n) {
  const Medium m = medium_from_albedo({0.75f, 0.45f, 0.32f}, {1.3f, 0.95f, 0.67f});
  const float R = 8.f;
  std::vector<double> w;
  w.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    Rng rng(hash_words(0x5ad0, static_cast<std::uint64_t>(i)));
    auto boundary = [&](glm::vec3 o, glm::vec3 d, float t_max) -> std::optional<float> {
      const float b = glm::dot(o, d), c = glm::dot(o, o) - R * R, disc = b * b - c;
      if (disc < 0.f) return std::nullopt;
      const float t = -b + std::sqrt(disc);
      if (t > 0.f && t < t_max) return t;
      return std::nullopt;
    };
    const WalkResult r = random_walk(m, {0.f, 0.f, R - 1e-4f}, {0.f, 0.f, -1.f}, rng, 256, boundary,
                                     WalkGuide{{0.f, 0.f, 1.f}, 0.75f});
    w.push_back(r.exited && r.position.z < 0.f ? r.weight.x : 0.0);
  }
  ShadowStats s;
  double m2 = 0;
  for (double v : w) s.mean += v, m2 += v * v, s.max = std::max(s.max, v);
  s.mean /= n;
  std::sort(w.begin(), w.end());
  double tail = 0;
  for (size_t i = w.size() - w.size() / 1000; i < w.size(); ++i) tail += w[i] * w[i];
  s.tail_share = tail / m2;
  return s;
}

TEST(RandomWalk, ShadowedTransportHasNoHeavyTail) {
  // Guided and classic walks are combined by MIS over whole walks, so a walk's red weight is at
  // most 1 / (1 - guide) = 4 times a classic walk's, itself at most the channel sum 3: 12. Mixing
  // the techniques per step instead let the factor compound: weights up to 27 here, and the top
  // 0.1 % of the walks carried 46 % of the second moment (now 24 %).
  const ShadowStats s = shadowed_transport(100000);
  EXPECT_LE(s.max, 12.0);
  EXPECT_LT(s.tail_share, 0.35);
  // Unbiased all the same: the classic walk alone (guide 0) gives the same mean within noise.
  EXPECT_NEAR(s.mean, 0.0456, 0.004);
}

}  // namespace
}  // namespace mien::render
