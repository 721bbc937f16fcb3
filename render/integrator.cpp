#include "render/integrator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <glm/geometric.hpp>

#include "render/bsdf.h"
#include "render/sss.h"

namespace mien::render {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
// The sampler dimensions of one bounce, from its first (2D values take two, even-aligned).
namespace dims {
constexpr std::uint32_t kLightPoint = 0;         // 2D: the point on the chosen area light
constexpr std::uint32_t kLightChoice = 2;        // which area light
constexpr std::uint32_t kLobe = 3;               // lobe choice (coat / base, reflect / refract)
constexpr std::uint32_t kDirection = 4;          // 2D: the BSDF direction (or walk entry)
constexpr std::uint32_t kRoulette = 6;           // Russian roulette
constexpr std::uint32_t kWalkChannel = 7;        // first hero channel of a subsurface walk
constexpr std::uint32_t kExitLightPoint = 8;     // 2D: light point for the walk's exit
constexpr std::uint32_t kExitChoiceFlight = 10;  // 2D: exit light choice (more than kSplitLights lights), first walk flight
constexpr std::uint32_t kEnvironment = 12;       // 2D: environment map NEE
constexpr std::uint32_t kExitEnvironment = 14;   // 2D: environment map NEE at the walk's exit
}  // namespace dims
constexpr std::uint32_t kDimsPerBounce = 16;
constexpr std::uint32_t kFirstBounceDim = 4;  // 0-1 filter, 2-3 lens
// Split copies of a stratified value are rotated by r2:: offsets (render/sampler.h).
using r2::kGolden;
constexpr float kR2x = r2::kX, kR2y = r2::kY;

// Walk exits sample every area light (light splitting) when there are at most this many; with
// more, each exit chooses one as other vertices do. Choosing among the studio's key, fill and rim
// left the count of key samples among a camera sample's three exits at two or three, a
// fluctuation of the skin's main light from sample to sample that splitting removes.
constexpr size_t kSplitLights = 4;

// Share of Dwivedi-guided steps in the subsurface walk (render/sss.h).
constexpr float kGuideProbability = 0.75f;

enum class Lobe { None = -1, Diffuse = 0, Specular = 1, Subsurface = 2 };

float power_heuristic(float a, float b) {
  const float a2 = a * a, b2 = b * b;
  return a2 + b2 > 0.f ? a2 / (a2 + b2) : 0.f;
}

float max3(glm::vec3 v) { return std::max(v.x, std::max(v.y, v.z)); }

// Offsets a ray origin off a surface, to the side `dir` leaves on.
glm::vec3 offset(glm::vec3 p, glm::vec3 ng, glm::vec3 dir) {
  const float eps = 1e-3f + 2e-5f * max3(glm::abs(p));
  return p + (glm::dot(dir, ng) >= 0.f ? ng : -ng) * eps;
}

struct Tally {
  PathSample* out;
  Lobe first = Lobe::None;  // the lobe chosen at the first hit decides the AOV of later light
  void add(glm::vec3 l, Lobe lobe) {
    if (!(std::isfinite(l.x) && std::isfinite(l.y) && std::isfinite(l.z))) return;
    out->beauty += l;
    switch (lobe) {
      case Lobe::Diffuse: out->diffuse += l; break;
      case Lobe::Specular: out->specular += l; break;
      case Lobe::Subsurface: out->sss += l; break;
      case Lobe::None: break;
    }
  }
};

}  // namespace


// One bounce's sample values, by named dimension (dims::k...) from the bounce's first.
struct Integrator::BounceSampler {
  const PixelSampler& sampler;
  std::uint32_t index;
  std::uint32_t first;
  float get1d(std::uint32_t d) const { return sampler.get1d(index, first + d); }
  glm::vec2 get2d(std::uint32_t d) const { return sampler.get2d(index, first + d); }
  std::uint64_t stream_seed(std::uint32_t stream) const { return sampler.stream_seed(index, stream); }
};

struct Integrator::Path {
  PathSample out;
  Tally tally{&out};
  Ray ray;
  glm::vec3 beta{1.f};
  bool prev_delta = true;   // the camera, or a smooth dielectric bounce
  float prev_pdf = 0.f;     // solid-angle pdf of the last non-delta BSDF sample
  glm::vec3 prev_p{0.f}, prev_ng{0.f};  // that vertex and its geometric normal (light choice)
  bool prev_each_light = false;         // that vertex sampled every area light (light splitting)
  // No non-delta vertex yet (the camera, then smooth dielectric bounces): only such a path
  // sees the cornea; after a diffuse, glossy or subsurface vertex, rays see the scene as
  // shadow rays do (EmbreeScene: the cornea lets them through).
  bool camera_chain = true;
  Lobe lobe = Lobe::None;   // AOV bucket of this path
  // The last vertex was camera-visible skin whose coat had its area-light direct lighting
  // estimated in full there (light samples + dedicated coat samples, MIS between them).
  bool coat_direct_done = false;
  explicit Path(const Ray& camera_ray) : ray(camera_ray) {}
  Path(const Path&) = delete;
  Path& operator=(const Path&) = delete;
  // Continues from the non-delta vertex (p, ng) along ray r, sampled with solid-angle pdf `pdf`.
  void continue_along(const Ray& r, float pdf, glm::vec3 p, glm::vec3 ng) {
    ray = r;
    prev_delta = false;
    prev_pdf = pdf;
    prev_p = p;
    prev_ng = ng;
    prev_each_light = false;
    camera_chain = false;
  }
};

// The hit's shading frame, oriented towards the viewer.
struct Integrator::Vertex {
  const SurfaceHit& hit;
  const ShadingPoint& sp;
  int bounce;
  glm::vec3 wo;
  bool front;    // wo is on the side the shading normal points to (outside)
  glm::vec3 ng;  // geometric normal towards the viewer
  glm::vec3 n;   // shading normal towards the viewer
  Frame frame;
  glm::vec3 wo_l;

  static glm::vec3 shading_normal(const SurfaceHit& hit, const ShadingPoint& sp, glm::vec3 wo, glm::vec3 ng) {
    glm::vec3 n = glm::dot(sp.n, ng) > 0.f ? sp.n : -sp.n;
    if (glm::dot(n, wo) <= 1e-4f) n = ng;  // shading normal facing away from the viewer
    return n;
  }
  Vertex(const SurfaceHit& h, const ShadingPoint& s, int b, glm::vec3 w)
      : hit(h), sp(s), bounce(b), wo(w),
        // Outside is where the shading normal points (robust to either triangle winding).
        front(glm::dot(glm::dot(h.ng, h.ns) >= 0.f ? h.ng : -h.ng, w) > 0.f),
        ng(glm::dot(h.ng, w) > 0.f ? h.ng : -h.ng),
        n(shading_normal(h, s, w, ng)),
        frame(n),
        wo_l(frame.to_local(w)) {}
};

Integrator::Integrator(const EmbreeScene& accel, const LightSet& lights, const EnvironmentMap& env,
                       const MaterialContext& materials, const RenderSettings& settings)
    : accel_(accel), lights_(lights), env_(env), materials_(materials), settings_(settings) {
  using LS = RenderSettings::LightSampling;
  use_nee_ = settings_.light_sampling != LS::BsdfOnly && !lights_.empty();
  // (With LightsOnly, environment light still arrives by BSDF sampling: the option concerns
  // the area lights.)
  use_bsdf_lights_ = settings_.light_sampling != LS::LightsOnly;
  env_nee_ = env_.importance_sampled() && settings_.light_sampling != LS::BsdfOnly;
}

template <class Eval>
void Integrator::sample_direct(Path& path, glm::vec3 p, glm::vec3 ng, glm::vec3 u_light, glm::vec2 u_env,
                               glm::vec3 weight, const Eval& eval, bool each_light) const {
  auto connect = [&](glm::vec3 wi, float distance, glm::vec3 radiance, float light_pdf, bool mis) {
    if (glm::dot(wi, ng) <= 0.f) return;
    float bsdf_pdf = 0.f;
    glm::vec3 f_diffuse(0.f), f_specular(0.f);
    eval(wi, &bsdf_pdf, &f_diffuse, &f_specular);
    if (max3(f_diffuse + f_specular) <= 0.f) return;
    const glm::vec3 o = offset(p, ng, wi);
    ++path.out.rays;
    const float t_max = std::isfinite(distance) ? distance * (1.f - 1e-4f) - 1e-3f : kInf;
    if (accel_.occluded(Ray{o, wi}, 0.f, t_max)) return;
    const float w = mis ? power_heuristic(light_pdf, bsdf_pdf) : 1.f;
    const glm::vec3 scale = weight * radiance * (w / light_pdf);
    if (path.lobe == Lobe::None) {
      path.tally.add(scale * f_diffuse, Lobe::Diffuse);
      path.tally.add(scale * f_specular, Lobe::Specular);
    } else {
      path.tally.add(scale * (f_diffuse + f_specular), path.lobe);
    }
  };
  LightSample ls;
  if (use_nee_ && each_light) {
    for (size_t i = 0; i < lights_.size(); ++i)
      if (lights_.sample_each(i, p, {u_light.x, u_light.y}, &ls))
        connect(ls.wi, ls.distance, ls.radiance, ls.pdf, use_bsdf_lights_);
  } else if (use_nee_ && lights_.sample(p, ng, u_light.z, {u_light.x, u_light.y}, &ls)) {
    connect(ls.wi, ls.distance, ls.radiance, ls.pdf, use_bsdf_lights_);
  }
  glm::vec3 wi, le;
  float pdf = 0.f;
  if (env_nee_ && env_.sample(u_env, &wi, &le, &pdf)) connect(wi, kInf, le, pdf, true);
}

bool Integrator::add_emission(Path& path, bool found, const SurfaceHit& hit) const {
  float tl = 0.f, lpdf = 0.f;
  glm::vec3 le;
  if (!lights_.intersect(path.ray, found ? hit.t : kInf, path.prev_p, path.prev_ng, &tl, &le, &lpdf,
                         path.prev_each_light))
    return false;
  const float w = path.coat_direct_done ? 0.f
                  : (path.prev_delta || !use_nee_) ? 1.f
                                                   : power_heuristic(path.prev_pdf, lpdf);
  path.tally.add(path.beta * le * w, path.lobe);
  return true;
}

void Integrator::add_environment(Path& path) const {
  const float w = (path.prev_delta || !env_nee_) ? 1.f : power_heuristic(path.prev_pdf, env_.pdf(path.ray.dir));
  path.tally.add(path.beta * env_.radiance(path.ray.dir) * w, path.lobe);
}

// --- Smooth dielectric (cornea) ------------------------------------------------------------
void Integrator::dielectric_bounce(Path& path, const Vertex& v, const BounceSampler& u) const {
  const float cos_o = glm::dot(v.wo, v.n);
  const float eta = v.front ? v.sp.ior : 1.f / v.sp.ior;  // n_transmitted / n_incident
  const float f = fresnel_dielectric(cos_o, eta);
  glm::vec3 wi;
  // Camera rays choose the reflection with probability q >= f (RenderSettings::
  // camera_reflection_min), so the catchlight — a few percent of Fresnel — converges; the
  // weights f/q and (1-f)/(1-q) keep it unbiased.
  const bool can_refract = refract(v.wo, v.n, eta, &wi);
  bool reflected = true;  // total internal reflection: weight 1
  if (can_refract) {
    const float q = v.bounce == 0 ? std::max(f, settings_.camera_reflection_min) : f;
    reflected = u.get1d(dims::kLobe) < q;
    path.beta *= reflected ? f / q : (1.f - f) / (1.f - q);
  }
  if (reflected) {
    wi = reflect(v.wo, v.n);
    if (path.lobe == Lobe::None) path.lobe = Lobe::Specular;
  }
  path.ray = Ray{offset(v.hit.p, v.hit.ng, wi), wi};
  path.prev_delta = true;
}

// --- Subsurface: dual-lobe coat over a random-walk volume ------------------------------------
bool Integrator::subsurface_bounce(Path& path, const Vertex& v, const BounceSampler& u) const {
  const SpecularCoat coat = v.sp.coat;
  const float fr = fresnel_dielectric(std::max(v.wo_l.z, 0.f), v.sp.ior) * coat.weight;
  const float p_spec = coat.weight > 0.f ? std::clamp(2.f * fr, 0.05f, 0.5f) : 0.f;
  // Direct light on the coat at camera hits: as many light samples as walks (rotated like
  // theirs) and as many dedicated coat-lobe samples, combined by the power heuristic; the
  // path's own specular continuation then no longer counts the area lights it hits. (With
  // a sampled lat-long map the coat keeps the path-tied scheme.)
  const bool coat_direct = v.bounce == 0 && use_nee_ && use_bsdf_lights_ && !env_nee_ && p_spec > 0.f;
  coat_direct_light(path, v, u, coat, p_spec, coat_direct);
  const float u_lobe = u.get1d(dims::kLobe);
  // The walks light their exits in every sample, with the weight 1 - fr of what enters the
  // skin; only the path's continuation chooses between the coat's reflection (p_spec) and the
  // first walk's exit (1 - p_spec). Choosing the whole lobe instead left a sample without its
  // subsurface light at probability p_spec: 5 % head-on, up to a half at grazing angles (the
  // face's sides and silhouette).
  const Lobe lobe = path.lobe;
  const glm::vec3 beta = path.beta;
  const bool coat_goes_on = u_lobe < p_spec;
  path.beta *= 1.f - fr;
  if (path.lobe == Lobe::None) path.lobe = Lobe::Subsurface;
  const bool walk_goes_on = random_walks(path, v, u, coat, 1.f / (1.f - p_spec), !coat_goes_on);
  if (!coat_goes_on) return walk_goes_on;
  path.beta = beta;
  path.lobe = lobe;
  return coat_reflection(path, v, u, coat, u_lobe, p_spec, coat_direct);
}

// The coat's direct light: n_coat light samples (rotated copies of the bounce's light sample,
// path-tied MIS weights unless coat_direct) and, when coat_direct, n_coat coat-lobe samples
// toward the area lights, the two combined by the power heuristic.
void Integrator::coat_direct_light(Path& path, const Vertex& v, const BounceSampler& u, const SpecularCoat& coat,
                                   float p_spec, bool coat_direct) const {
  const int n_coat = v.bounce == 0 ? std::max(1, settings_.sss_walks) : 1;
  const glm::vec2 ul = u.get2d(dims::kLightPoint);
  const float us = u.get1d(dims::kLightChoice);
  const glm::vec2 ue = u.get2d(dims::kEnvironment);
  for (int k = 0; k < n_coat; ++k) {
    const float shift = static_cast<float>(k) / static_cast<float>(n_coat);
    sample_direct(path, v.hit.p, v.ng,
                  glm::vec3(rotate_sample(ul.x, shift, kGolden), rotate_sample(ul.y, shift, kR2x),
                            rotate_sample(us, shift, 1.f)),
                  glm::vec2(rotate_sample(ue.x, shift, kGolden), rotate_sample(ue.y, shift, kR2x)),
                  path.beta / static_cast<float>(n_coat),
                  [&](glm::vec3 wi, float* pdf, glm::vec3* fd, glm::vec3* fs) {
                    (void)fd;
                    float spdf = 0.f;
                    *fs = glm::vec3(coat.eval(v.wo_l, v.frame.to_local(wi), &spdf));
                    *pdf = coat_direct ? spdf : p_spec * spdf;
                  });
  }
  for (int k = 0; coat_direct && k < n_coat; ++k) {
    Rng crng(u.stream_seed(0x40000u + static_cast<std::uint32_t>(k)));
    glm::vec3 wi_l;
    if (!coat.sample(v.wo_l, crng.next_float(), {crng.next_float(), crng.next_float()}, &wi_l)) continue;
    float spdf = 0.f;
    const float value = coat.eval(v.wo_l, wi_l, &spdf);
    const glm::vec3 wi = v.frame.to_world(wi_l);
    if (spdf <= 0.f || value <= 0.f || glm::dot(wi, v.ng) <= 0.f) continue;
    const Ray r{offset(v.hit.p, v.hit.ng, wi), wi};
    float tl = 0.f, lpdf = 0.f;
    glm::vec3 le;
    if (!lights_.intersect(r, kInf, v.hit.p, v.ng, &tl, &le, &lpdf)) continue;
    ++path.out.rays;
    if (accel_.occluded(r, 0.f, tl * (1.f - 1e-4f) - 1e-3f)) continue;
    const float w = power_heuristic(spdf, lpdf);
    path.tally.add(path.beta * le * (value * w / (spdf * static_cast<float>(n_coat))),
                   path.lobe == Lobe::None ? Lobe::Specular : path.lobe);
  }
}

// The path continues by the coat's reflection (chosen with probability p_spec).
bool Integrator::coat_reflection(Path& path, const Vertex& v, const BounceSampler& u, const SpecularCoat& coat,
                                 float u_lobe, float p_spec, bool coat_direct) const {
  glm::vec3 wi_l;
  if (!coat.sample(v.wo_l, u_lobe / p_spec, u.get2d(dims::kDirection), &wi_l)) return false;
  float spdf = 0.f;
  const float value = coat.eval(v.wo_l, wi_l, &spdf);
  if (spdf <= 0.f || value <= 0.f) return false;
  const glm::vec3 wi = v.frame.to_world(wi_l);
  if (glm::dot(wi, v.ng) <= 0.f) return false;
  path.beta *= value / (p_spec * spdf);
  if (path.lobe == Lobe::None) path.lobe = Lobe::Specular;
  path.coat_direct_done = coat_direct;
  path.continue_along(Ray{offset(v.hit.p, v.hit.ng, wi), wi}, p_spec * spdf, v.hit.p, v.ng);
  return true;
}

// Walk splitting: at a camera-visible subsurface hit several walks share the sample; each
// lights its exit by next-event estimation (every area light, see kSplitLights; the
// environment) with weight 1/N and only the first continues the path (as a Lambertian vertex at
// its exit; with `continue_path`, its weight scaled by `continuation_scale`, the inverse of
// the probability that the walks were chosen to go on). Walk k's first hero channel, first flight and exit
// light sample are the first walk's values rotated by k/N (each walk alone is distributed as
// one unsplit walk, so the sum stays unbiased), so with N = 3 every channel leads a walk.
bool Integrator::random_walks(Path& path, const Vertex& v, const BounceSampler& u, const SpecularCoat& coat,
                              float continuation_scale, bool continue_path) const {
  const SurfaceHit& hit = v.hit;
  const Medium medium = medium_from_albedo(v.sp.albedo, v.sp.mfp_mm);
  const unsigned body = hit.walk;  // the walk stays in its own body (render/embree_scene.h)
  const int walks = v.bounce == 0 ? std::max(1, settings_.sss_walks) : 1;
  const float inv_walks = 1.f / static_cast<float>(walks);
  const glm::vec2 ud0 = u.get2d(dims::kDirection);
  const float u_channel0 = u.get1d(dims::kWalkChannel);
  const glm::vec2 u_light0 = u.get2d(dims::kExitLightPoint);
  const glm::vec2 u_select_flight0 = u.get2d(dims::kExitChoiceFlight);
  const glm::vec2 u_env0 = u.get2d(dims::kExitEnvironment);
  const auto bounce_stream = static_cast<std::uint32_t>(v.bounce);
  const bool each_light = lights_.size() <= kSplitLights;
  glm::vec3 walk0_weight(0.f);
  glm::vec3 xp(0.f), xng(0.f), xn(0.f);
  Rng rng(u.stream_seed(bounce_stream));
  for (int k = walks - 1; k >= 0; --k) {
    const float shift = static_cast<float>(k) * inv_walks;
    Rng walk_rng(k == 0 ? u.stream_seed(bounce_stream)
                        : u.stream_seed(bounce_stream + 4096u * static_cast<std::uint32_t>(k)));
    // Enter: half diffusely, half through the rough dielectric boundary.
    glm::vec3 in;
    const glm::vec2 ud(rotate_sample(ud0.x, shift, kGolden), rotate_sample(ud0.y, shift, kR2x));
    if (walk_rng.next_float() < 0.5f) {
      in = -v.frame.to_world(sample_cosine_hemisphere(ud));
    } else {
      const glm::vec3 m = v.frame.to_world(sample_ggx_vndf(v.wo_l, std::max(coat.alpha, 0.05f), ud));
      if (!refract(v.wo, m, v.sp.ior, &in) || glm::dot(in, v.ng) >= 0.f)
        in = -v.frame.to_world(sample_cosine_hemisphere(ud));
    }
    const float first_u[2] = {rotate_sample(u_channel0, shift, 1.f), rotate_sample(u_select_flight0.y, shift, kR2y)};
    SurfaceHit exit_hit;
    auto boundary = [&](glm::vec3 o, glm::vec3 d, float t_max) -> std::optional<float> {
      ++path.out.rays;
      if (accel_.intersect(Ray{o, d}, 0.f, t_max, &exit_hit, false, body)) return exit_hit.t;
      return std::nullopt;
    };
    const WalkResult walk = random_walk(medium, offset(hit.p, hit.ng, in), in, walk_rng, settings_.sss_max_steps,
                                        boundary, WalkGuide{v.ng, kGuideProbability}, first_u, path.beta);
    if (!walk.exited) continue;
    // The exit point is a Lambertian vertex facing out of the medium.
    const glm::vec3 wng = glm::dot(exit_hit.ng, walk.direction) > 0.f ? exit_hit.ng : -exit_hit.ng;
    const glm::vec3 wn = glm::dot(exit_hit.ns, wng) > 0.f ? exit_hit.ns : -exit_hit.ns;
    const glm::vec3 u_light(rotate_sample(u_light0.x, shift, kGolden), rotate_sample(u_light0.y, shift, kR2x),
                            rotate_sample(u_select_flight0.x, shift, 1.f));
    const glm::vec2 u_env(rotate_sample(u_env0.x, shift, kGolden), rotate_sample(u_env0.y, shift, kR2x));
    sample_direct(path, walk.position, wng, u_light, u_env, path.beta * walk.weight * inv_walks,
                  [&](glm::vec3 wi, float* pdf, glm::vec3* fd, glm::vec3* fs) {
                    (void)fs;
                    const float c = std::max(0.f, glm::dot(wi, wn));
                    *fd = glm::vec3(c / kPi);
                    *pdf = c / kPi;
                  },
                  each_light);
    if (k == 0) {
      walk0_weight = walk.weight;
      xp = walk.position;
      xng = wng;
      xn = wn;
      rng = walk_rng;
    }
  }
  if (!continue_path || !(max3(walk0_weight) > 0.f)) return false;
  path.beta *= walk0_weight * continuation_scale;
  const Frame xf(xn);
  const glm::vec3 wi = xf.to_world(sample_cosine_hemisphere({rng.next_float(), rng.next_float()}));
  if (glm::dot(wi, xng) <= 0.f) return false;
  path.continue_along(Ray{offset(xp, xng, wi), wi}, std::max(0.f, glm::dot(wi, xn)) / kPi, xp, xng);
  path.prev_each_light = each_light;
  return true;
}

// --- Diffuse + coat (teeth, tongue, iris, cavity, hair; also skin seen from inside) ----------
bool Integrator::diffuse_bounce(Path& path, const Vertex& v, const BounceSampler& u) const {
  const ShadingPoint& sp = v.sp;
  SpecularCoat coat = sp.coat;
  const bool has_coat = coat.weight > 0.f && sp.kind != Material::Kind::Subsurface;
  if (!has_coat) coat.weight = 0.f;
  const float fr = has_coat ? fresnel_dielectric(std::max(v.wo_l.z, 0.f), sp.ior) * coat.weight : 0.f;
  const float p_spec = has_coat ? std::clamp(0.5f * (fr + 0.25f), 0.05f, 0.5f) : 0.f;
  const glm::vec3 kd = sp.albedo * (1.f - fr);
  auto eval = [&](glm::vec3 wi, float* pdf, glm::vec3* fd, glm::vec3* fs) {
    const glm::vec3 wi_l = v.frame.to_local(wi);
    float spdf = 0.f;
    const float c = std::max(0.f, wi_l.z);
    *fd = kd * (c / kPi);
    *fs = glm::vec3(has_coat ? coat.eval(v.wo_l, wi_l, &spdf) : 0.f);
    *pdf = p_spec * spdf + (1.f - p_spec) * c / kPi;
  };
  const glm::vec2 ul = u.get2d(dims::kLightPoint);
  sample_direct(path, v.hit.p, v.ng, glm::vec3(ul, u.get1d(dims::kLightChoice)), u.get2d(dims::kEnvironment),
                path.beta, eval);
  const float u_lobe = u.get1d(dims::kLobe);
  glm::vec3 wi_l;
  if (u_lobe < p_spec) {
    if (!coat.sample(v.wo_l, u_lobe / p_spec, u.get2d(dims::kDirection), &wi_l)) return false;
  } else {
    wi_l = sample_cosine_hemisphere(u.get2d(dims::kDirection));
  }
  const glm::vec3 wi = v.frame.to_world(wi_l);
  if (glm::dot(wi, v.ng) <= 0.f) return false;
  float pdf = 0.f;
  glm::vec3 fd, fs;
  eval(wi, &pdf, &fd, &fs);
  if (pdf <= 0.f) return false;
  if (path.lobe == Lobe::None) path.lobe = u_lobe < p_spec ? Lobe::Specular : Lobe::Diffuse;
  path.beta *= (fd + fs) / pdf;
  path.continue_along(Ray{offset(v.hit.p, v.hit.ng, wi), wi}, pdf, v.hit.p, v.ng);
  return true;
}

// Russian roulette after three bounces; false when the path ends.
bool Integrator::russian_roulette(Path& path, int bounce, const BounceSampler& u) const {
  if (bounce >= 3) {
    const float q = std::min(0.95f, max3(path.beta));
    if (u.get1d(dims::kRoulette) >= q) return false;
    path.beta /= q;
  }
  return max3(path.beta) > 0.f;
}

PathSample Integrator::trace(const Ray& camera_ray, const PixelSampler& sampler,
                             std::uint32_t index) const {
  Path path(camera_ray);
  PathSample& out = path.out;
  for (int bounce = 0;; ++bounce) {
    const BounceSampler u{sampler, index, kFirstBounceDim + kDimsPerBounce * static_cast<std::uint32_t>(bounce)};
    SurfaceHit hit;
    const bool found = accel_.intersect(path.ray, 0.f, kInf, &hit, bounce == 0,
                                        path.camera_chain ? kMaskVisible : kMaskShadow);
    ++out.rays;
    // Emission from area lights reached by BSDF sampling.
    if (bounce > 0 && use_bsdf_lights_ && add_emission(path, found, hit)) break;
    path.coat_direct_done = false;  // only the next emission check after that vertex skips lights
    if (!found) {
      add_environment(path);
      break;
    }

    const ShadingPoint sp = materials_.shade(hit);
    const Vertex v(hit, sp, bounce, -path.ray.dir);
    if (bounce == 0) {
      out.alpha = 1.f;
      out.distance = hit.t;
      out.normal = hit.ns;
      out.wrinkle = hit.wrinkle;
      out.wrinkle_crease = hit.crease;
      out.wrinkle_fine = hit.hair ? 0.f : materials_.fine_line_depth(hit.pref);
      out.part = hit.part;
      out.hair = hit.hair;
      out.albedo = sp.kind == Material::Kind::Dielectric ? glm::vec3(1.f) : sp.albedo;
    }
    if (bounce >= settings_.max_bounces) break;
    if (sp.kind == Material::Kind::Dielectric) {
      dielectric_bounce(path, v, u);  // delta: no roulette
      continue;
    }
    const bool goes_on = sp.kind == Material::Kind::Subsurface && v.front ? subsurface_bounce(path, v, u)
                                                                          : diffuse_bounce(path, v, u);
    if (!goes_on || !russian_roulette(path, bounce, u)) break;
  }
  return out;
}

}  // namespace mien::render
