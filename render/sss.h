#pragma once
// Volumetric random-walk subsurface scattering (Chiang, Kutz & Burley 2016; as in Cycles and
// Arnold). In: a medium given by a multiple-scattering albedo and a mean free path per channel
// (mm), an entry point and direction, a random stream, and a boundary query (the next surface
// along a ray). Out: where and in which direction the walk leaves the medium and the spectral
// throughput weight. Distances are sampled from one channel chosen by throughput (the path's
// times the walk's), weighted by the one-sample MIS over all three channels (spectral MIS), so no
// channel is starved.
#include <cmath>
#include <optional>

#include <glm/vec3.hpp>

#include "render/bsdf.h"
#include "render/sampler.h"

namespace mien::render {

struct Medium {
  glm::vec3 sigma_t{1.f};  // extinction, 1/mm
  glm::vec3 albedo{1.f};   // single-scattering albedo sigma_s / sigma_t
};

// Chiang et al. 2016's inversion: the single-scattering albedo whose random walk returns the
// multiple-scattering albedo A; sigma_t = 1 / mfp.
Medium medium_from_albedo(glm::vec3 multiple_scattering_albedo, glm::vec3 mfp_mm);

struct WalkResult {
  bool exited = false;
  glm::vec3 position{0.f}, direction{0.f};
  glm::vec3 weight{0.f};
  int steps = 0;
};

// Dwivedi's diffusion eigenvalue nu0 for isotropic scattering with single-scattering albedo
// alpha (d'Eon's fit, "A Hitchhiker's Guide to Multiple Scattering", eq. 67).
float dwivedi_nu0(float alpha);

// Guided sampling (Krivanek & d'Eon 2014, "A zero-variance-based sampling scheme for Monte
// Carlo subsurface scattering"): with probability `guide` a walk is guided — after each
// scattering event its direction follows Dwivedi's phase function about `axis` (the entry
// surface's outward normal) and every flight's distance uses the stretched extinction
// sigma_t (1 - mu / nu0) (the first flight, whose direction is given, is only shortened or
// stretched); otherwise it is a classic walk (isotropic scattering, exponential flights). The two
// techniques are combined by one-sample MIS over the whole walk (Veach 1997, ch. 9): the weight
// divides the walk's transport by the mixture (1 - guide) P_classic + guide P_guided of the two
// whole-walk pdfs, kept as the classic-normalised throughput and the log of P_guided / P_classic.
// The three channels are combined by spectral MIS at every flight (the channel drawn in
// proportion to that throughput times the path's), inside each technique's pdf.
//
// Why whole walks: mixing the techniques step by step instead (each flight's pdf the mixture)
// is also unbiased, but then each step where the guide is wrong (the walk heading away from the
// axis, as in curved or thin skin and in long walks from shadowed skin to a lit exit) multiplies
// the weight by up to 1 / (1 - guide), and those factors compound over a long walk: rare walks
// with weights of 10-30 in the long-mfp red channel, seen as red fireflies in shadowed skin.
// With whole-walk MIS a walk's weight is at most 1 / (1 - guide) times a classic walk's, which
// spectral MIS keeps at most 1 per channel sum (before Russian roulette), however long it is.
struct WalkGuide {
  glm::vec3 axis{0.f, 0.f, 1.f};
  float probability = 0.f;  // 0 = classic random walk
};

namespace detail {
struct DwivediLobe {
  float nu0, log_ratio;  // log((nu0 + 1) / (nu0 - 1))
  float pdf(float mu) const { return 1.f / (2.f * kPi * log_ratio * (nu0 - mu)); }
  float sample(float u) const { return nu0 - (nu0 + 1.f) * std::exp(-u * log_ratio); }
};
inline glm::vec3 around(glm::vec3 axis, float mu, float phi) {
  const Frame f(axis);
  const float s = std::sqrt(std::max(0.f, 1.f - mu * mu));
  return f.to_world({s * std::cos(phi), s * std::sin(phi), mu});
}
}  // namespace detail

// `boundary(origin, dir, t_max)` returns the distance to the first surface within t_max, if any.
// `first_u`, when given, holds two uniforms for the first step (the hero channel and the first
// flight distance) so that a caller can stratify them across samples; otherwise `rng` draws them.
// `path_weight` is the throughput the path brings to the walk (the caller multiplies the result
// by it): hero channels are drawn in proportion to path_weight * the walk's throughput, as Cycles
// does, so the product the caller keeps, not each factor, is what spectral MIS bounds. A walk
// entered by a path that an earlier walk left mostly red then draws mostly red flights, where
// drawing by its own throughput alone would multiply a red-heavy path by a second factor of up
// to 3 in red (the heavy tail of light passed from skin to skin). A tenth of each choice stays
// with the walk's own throughput (a defensive mixture), so a channel the path barely carries
// keeps a probability; a channel it does not carry at all (a pure-cyan surface's red) is not
// walked, and Russian roulette judges the product. Unbiased for any weight >= 0.
template <class Boundary>
WalkResult random_walk(const Medium& m, glm::vec3 p, glm::vec3 dir, Rng& rng, int max_steps,
                       Boundary&& boundary, const WalkGuide& guide = {},
                       const float* first_u = nullptr, glm::vec3 path_weight = glm::vec3(1.f)) {
  WalkResult r;
  detail::DwivediLobe lobe[3];
  for (int c = 0; c < 3; ++c) {
    lobe[c].nu0 = dwivedi_nu0(m.albedo[c]);
    lobe[c].log_ratio = std::log((lobe[c].nu0 + 1.f) / (lobe[c].nu0 - 1.f));
  }
  const float g = guide.probability;
  constexpr float kIsotropic = 1.f / (4.f * kPi);
  // The technique, once for the whole walk.
  const bool guided = g > 0.f && rng.next_float() < g;
  // transport / P_classic (classic-normalised), over the channels the path carries
  glm::vec3 throughput(path_weight.x > 0.f, path_weight.y > 0.f, path_weight.z > 0.f);
  const float most_carried = std::max(path_weight.x, std::max(path_weight.y, path_weight.z));
  double log_ratio = 0.0;     // log(P_guided / P_classic) of the walk so far
  float rr_scale = 1.f;       // 1 / the Russian roulette survival probabilities
  // The walk's weight per unit of `throughput`: P_classic / mixture pdf.
  auto mis = [&] {
    if (g <= 0.f) return 1.0;
    return 1.0 / ((1.0 - g) + g * std::exp(std::min(log_ratio, 700.0)));
  };
  for (int step = 0; step < max_steps; ++step) {
    r.steps = step + 1;
    const float sum = throughput.x + throughput.y + throughput.z;
    if (!(sum > 0.f)) return r;
    const glm::vec3 lead = throughput * path_weight;
    const float lead_sum = lead.x + lead.y + lead.z;
    constexpr float kOwn = 0.1f;  // the defensive share
    const glm::vec3 prob = lead_sum > 0.f ? (1.f - kOwn) * lead / lead_sum + kOwn * throughput / sum
                                          : throughput / sum;
    // Pick the channel (by `prob`) and, after the first flight, the direction.
    const float uc = (step == 0 && first_u) ? first_u[0] : rng.next_float();
    const int c = uc < prob.x ? 0 : (uc < prob.x + prob.y ? 1 : 2);
    const bool sampled_dir = step > 0;
    if (sampled_dir) {
      const float u1 = rng.next_float(), u2 = rng.next_float();
      dir = guided ? detail::around(guide.axis, lobe[c].sample(u1), 2.f * kPi * u2)
                   : sample_uniform_sphere({u1, u2});
    }
    const float mu = glm::dot(dir, guide.axis);
    // Extinction each technique uses for each channel along this direction.
    glm::vec3 sig_guided;
    for (int k = 0; k < 3; ++k) sig_guided[k] = m.sigma_t[k] * (1.f - mu / lobe[k].nu0);
    const float sig = guided ? sig_guided[c] : m.sigma_t[c];
    const float t = -std::log(1.f - ((step == 0 && first_u) ? first_u[1] : rng.next_float())) / sig;
    // Each technique's pdf of this flight's (direction, distance), mixed over the channels:
    // density of stopping at `dist` (scatter) or probability of flying past it (exit).
    auto pdfs = [&](float dist, bool density, float* classic, float* steered) {
      float pc = 0.f, pg = 0.f;
      for (int k = 0; k < 3; ++k) {
        const float dir_c = sampled_dir ? kIsotropic : 1.f, dir_g = sampled_dir ? lobe[k].pdf(mu) : 1.f;
        pc += prob[k] * dir_c * std::exp(-m.sigma_t[k] * dist) * (density ? m.sigma_t[k] : 1.f);
        pg += prob[k] * dir_g * std::exp(-sig_guided[k] * dist) * (density ? sig_guided[k] : 1.f);
      }
      *classic = pc;
      *steered = pg;
    };
    const float phase = sampled_dir ? kIsotropic : 1.f;
    const std::optional<float> hit = boundary(p, dir, t);
    const float d = hit ? *hit : t;
    float pc = 0.f, pg = 0.f;
    pdfs(d, !hit, &pc, &pg);
    // (A flight whose classic pdf underflows carries no measurable transport: absorbed.)
    if (!(pc > 0.f)) return r;
    const glm::vec3 tr(std::exp(-m.sigma_t.x * d), std::exp(-m.sigma_t.y * d), std::exp(-m.sigma_t.z * d));
    throughput *= tr * (phase / pc) * (hit ? glm::vec3(1.f) : m.albedo * m.sigma_t);
    log_ratio += std::log(static_cast<double>(pg)) - std::log(static_cast<double>(pc));
    if (hit) {
      r.exited = true;
      r.position = p + dir * d;
      r.direction = dir;
      r.weight = throughput * static_cast<float>(mis()) * rr_scale;
      return r;
    }
    p += dir * t;
    // Russian roulette once the walk carries little, judged on the classic-normalised
    // throughput times the path's weight (over its largest channel): the MIS factor stays at
    // most 1 / (1 - guide) whatever the walk does later, so a survivor's weight stays bounded
    // (judging the full weight would let a guided walk that is rouletted while its MIS factor
    // is small grow without bound afterwards).
    const glm::vec3 kept = throughput * path_weight;
    const float q = std::max(kept.x, std::max(kept.y, kept.z)) / most_carried * rr_scale;
    if (q < 0.1f) {
      if (rng.next_float() >= q * 10.f) return r;
      rr_scale /= q * 10.f;
    }
  }
  return r;  // did not leave within max_steps: absorbed
}

}  // namespace mien::render
