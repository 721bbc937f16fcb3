#pragma once
// Integrator: unidirectional path tracing with next-event estimation to the area lights (each
// light chosen by its estimated contribution at the receiver, render/lights.h) and
// multiple importance sampling (power heuristic) against BSDF sampling, Russian roulette after
// three bounces and a hard bounce limit. Skin and other Subsurface parts scatter through a
// dual-lobe GGX coat over a random-walk volume (render/sss.h) entered through a rough dielectric;
// the walk's exit point continues the path as a Lambertian vertex. At camera-visible subsurface
// hits the sample is split into RenderSettings::sss_walks walks (each lit at its exit by NEE with
// weight 1/N, the first one continuing the path) whose first hero channel, first flight and
// exit light sample are one stratified value rotated by k/N, so every channel leads a walk;
// the specular coat there gets as many (rotated) light samples and as many dedicated coat-lobe
// samples toward the area lights (power heuristic between the two; the path's own specular
// continuation then skips the area lights), so skin highlights converge like the diffuse light.
// A walk is bounded only by the surfaces of its own body, one tissue of one mesh (render/embree_scene.h). The cornea is a smooth
// dielectric (refraction and a wet mirror highlight) that only the camera's specular chain sees:
// shadow rays pass through it, and so does every ray after a diffuse, glossy or subsurface
// vertex, so next-event estimation and BSDF sampling see the same scene and MIS holds (the
// iris is lit through the cornea by both). This leaves out the cornea's caustics — the key
// light reflected or focused by it onto the sclera and lids, paths no light sample can find,
// which were bright outliers beside the eyes — as a renderer that does not trace caustics does
// (RenderMan's PxrPathTracer, allowCaustics off): on frame 20 of the default scene it lowers the
// mean of the eyes' pixels by 1.0 % (4.6 % in the sclera beside the cornea) and of the skin
// around them by less than 0.1 %, and the 0.999-quantile pixel error of an adaptive frame by 9 %.
// Area lights are not seen by camera rays.
//
// Out per camera sample: beauty radiance and the AOVs (first-hit albedo, normal, distance,
// coverage, and beauty split by first-hit lobe into diffuse / specular / sss).
#include <cstdint>

#include <glm/vec3.hpp>

#include "render/bsdf.h"
#include "render/camera.h"
#include "render/embree_scene.h"
#include "render/environment.h"
#include "render/lights.h"
#include "render/materials.h"
#include "render/sampler.h"
#include "render/scene.h"

namespace mien::render {

struct PathSample {
  glm::vec3 beauty{0.f}, diffuse{0.f}, specular{0.f}, sss{0.f};
  glm::vec3 albedo{0.f}, normal{0.f};
  float distance = 0.f;  // along the camera ray to the first hit; 0 when it escapes
  float alpha = 0.f;     // 1 when the camera ray hit geometry
  float wrinkle = 0.f;   // wrinkle depth (mm) at the first hit
  float wrinkle_fine = 0.f;  // fine-line depth (mm) at the first hit (render/fine_lines.h)
  float wrinkle_crease = 0.f;  // cage crease sharpness / 10 at the first hit (RefinedMesh::crease)
  surface::Part part = surface::Part::Skin;  // part of the first hit (when alpha is 1)
  bool hair = false;                          // the first hit was a brow or lash curve
  std::uint64_t rays = 0;
};

// The implementation follows pbrt-v4's Li / SampleLd split: trace() walks the path and hands each
// vertex to the function of its material's lobes (dielectric, subsurface coat + walk, diffuse +
// coat); direct light goes through one next-event estimator. Each bounce draws its sample values
// from named dimensions (integrator.cpp, namespace dims) of a 16-dimension block.
class Integrator {
 public:
  Integrator(const EmbreeScene& accel, const LightSet& lights, const EnvironmentMap& env,
             const MaterialContext& materials, const RenderSettings& settings);
  PathSample trace(const Ray& camera_ray, const PixelSampler& sampler, std::uint32_t index) const;

 private:
  struct Path;           // the path's state from vertex to vertex
  struct Vertex;         // the shading frame at one hit
  struct BounceSampler;  // one bounce's sample values by named dimension

  // Area light emission reached by BSDF sampling (true: the path ends there).
  bool add_emission(Path& path, bool found, const SurfaceHit& hit) const;
  // The environment seen by an escaping ray.
  void add_environment(Path& path) const;
  // Next-event estimation at p to one area light (u_light: point xy, choice z) and, for a
  // lat-long map, to the environment (u_env), scaled by `weight`; eval(wi, &pdf, &f_diffuse,
  // &f_specular) gives the lobes' f*cos and their sampling pdf for MIS.
  // With `each_light` every area light is sampled once instead of one chosen (light splitting).
  template <class Eval>
  void sample_direct(Path& path, glm::vec3 p, glm::vec3 ng, glm::vec3 u_light, glm::vec2 u_env, glm::vec3 weight,
                     const Eval& eval, bool each_light = false) const;
  // The lobes. Each returns false when the path ends at this vertex.
  void dielectric_bounce(Path& path, const Vertex& v, const BounceSampler& u) const;
  bool subsurface_bounce(Path& path, const Vertex& v, const BounceSampler& u) const;
  void coat_direct_light(Path& path, const Vertex& v, const BounceSampler& u, const SpecularCoat& coat, float p_spec,
                         bool coat_direct) const;
  bool coat_reflection(Path& path, const Vertex& v, const BounceSampler& u, const SpecularCoat& coat, float u_lobe,
                       float p_spec, bool coat_direct) const;
  bool random_walks(Path& path, const Vertex& v, const BounceSampler& u, const SpecularCoat& coat,
                    float continuation_scale, bool continue_path) const;
  bool diffuse_bounce(Path& path, const Vertex& v, const BounceSampler& u) const;
  bool russian_roulette(Path& path, int bounce, const BounceSampler& u) const;

  const EmbreeScene& accel_;
  const LightSet& lights_;
  const EnvironmentMap& env_;
  const MaterialContext& materials_;
  RenderSettings settings_;
  bool use_nee_;          // next-event estimation to the area lights
  bool use_bsdf_lights_;  // BSDF-sampled paths collect the area lights (MIS when both)
  bool env_nee_;          // next-event estimation to an importance-sampled lat-long map
};

}  // namespace mien::render
