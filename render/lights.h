#pragma once
// Area lights: one-sided rectangles and disks (render::Light), sampled by area for next-event
// estimation and intersected analytically by BSDF-sampled rays so that the two strategies can be
// combined with multiple importance sampling. Also the default three-point studio rig.
// In: std::vector<Light>. Out: light samples and hits with solid-angle pdfs that already include
// the probability of choosing the light (lights are chosen in proportion to their power).
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "render/camera.h"
#include "render/scene.h"

namespace mien::render {

struct LightSample {
  glm::vec3 wi;         // unit, from the shading point to the light
  float distance;       // to the sampled point
  glm::vec3 radiance;   // emitted towards the shading point (0 if it sees the back)
  float pdf;            // solid angle, including the choice of light
};

class LightSet {
 public:
  explicit LightSet(const std::vector<Light>& lights);
  bool empty() const { return lights_.empty(); }
  // A point on one light seen from `from`; false when nothing can be sampled. Lights are
  // chosen in proportion to their power.
  bool sample(glm::vec3 from, float u_select, glm::vec2 u, LightSample* s) const;
  // The same for a receiver at `from` whose surface (geometric) normal is `normal`: each light is
  // chosen in proportion to an estimate of what it sends there (power x cosine at the light /
  // distance^2 x how far it rises above the receiver's plane), mixed 90/10 with an even choice
  // among the lights that can reach the receiver at all; lights wholly below its plane or facing
  // away are never chosen. A zero normal falls back to the choice by power.
  bool sample(glm::vec3 from, glm::vec3 normal, float u_select, glm::vec2 u, LightSample* s) const;
  // Light splitting: a point on light i (0 <= i < size()) seen from `from`, with the pdf of
  // that point alone, for a receiver that samples every light once instead of choosing one.
  size_t size() const { return lights_.size(); }
  bool sample_each(size_t i, glm::vec3 from, glm::vec2 u, LightSample* s) const;
  // The closest light the ray hits before t_max: its distance, radiance and the pdf sample()
  // would have given that direction (from the ray's origin, lights chosen by power).
  bool intersect(const Ray& ray, float t_max, float* t, glm::vec3* radiance, float* pdf) const;
  // The same with the pdf sample(from, normal, ...) would have given (`from` is the receiver the
  // ray left, before any offset of its origin), or with `each`, the pdf sample_each() would have
  // given (the receiver sampled every light).
  bool intersect(const Ray& ray, float t_max, glm::vec3 from, glm::vec3 normal, float* t,
                 glm::vec3* radiance, float* pdf, bool each = false) const;
  // Total emitted power (radiance * area * pi, summed over channels' mean) — for tests.
  float total_power() const;

 private:
  struct Emitter {
    Light::Shape shape;
    glm::vec3 centre, normal, axis_u, axis_v;  // axes are unit
    float half_u, half_v, area;                // Disk: half_u = radius
    float bound_radius;                        // of a sphere about centre holding the light
    glm::vec3 radiance;
    float select_pdf;
  };
  bool hit(const Emitter& e, const Ray& ray, float* t) const;
  // A point on light e seen from `from`; pdf in solid angle without the choice of the light.
  bool sample_point(const Emitter& e, glm::vec3 from, glm::vec2 u, LightSample* s) const;
  // Probability of choosing light i for a receiver (see sample()); fills probs[0..size).
  void select_probabilities(glm::vec3 from, glm::vec3 normal, float* probs) const;
  static constexpr size_t kMaxSpatial = 16;  // more lights than this: choice by power
  std::vector<Emitter> lights_;
  std::vector<float> cdf_;
};

// Key (large soft box, front-left-above), fill (larger, dimmer, front-right) and rim (a disk
// behind and above) lights for a subject of the given size (mm) centred at subject_centre.
std::vector<Light> studio_rig(glm::vec3 subject_centre, float subject_size_mm);

// An 85 mm portrait camera in front of the subject (+Z), framing it with some headroom for an
// image of the given aspect (width / height).
Camera default_portrait_camera(glm::vec3 subject_centre, float subject_size_mm, float aspect = 1.f);

}  // namespace mien::render
