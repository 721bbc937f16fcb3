#include "render/lights.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <glm/geometric.hpp>

#include "render/bsdf.h"

namespace mien::render {

LightSet::LightSet(const std::vector<Light>& lights) {
  float total = 0.f;
  std::vector<float> power;
  for (const Light& l : lights) {
    Emitter e{};
    e.shape = l.shape;
    e.centre = l.position;
    const glm::vec3 to = l.target - l.position;
    if (glm::length(to) <= 0.f) throw std::invalid_argument("light: target equals position");
    if (!(l.size_mm.x > 0.f) || (l.shape == Light::Shape::Rect && !(l.size_mm.y > 0.f)))
      throw std::invalid_argument("light: size must be positive");
    if (l.intensity < 0.f) throw std::invalid_argument("light: negative intensity");
    e.normal = glm::normalize(to);
    glm::vec3 u = glm::cross(l.up, e.normal);
    if (glm::length(u) < 1e-6f) u = Frame(e.normal).t;
    e.axis_u = glm::normalize(u);
    e.axis_v = glm::cross(e.normal, e.axis_u);
    if (l.shape == Light::Shape::Rect) {
      e.half_u = 0.5f * l.size_mm.x;
      e.half_v = 0.5f * l.size_mm.y;
      e.area = l.size_mm.x * l.size_mm.y;
      e.bound_radius = std::sqrt(e.half_u * e.half_u + e.half_v * e.half_v);
    } else {
      e.half_u = e.half_v = 0.5f * l.size_mm.x;
      e.area = kPi * e.half_u * e.half_u;
      e.bound_radius = e.half_u;
    }
    e.radiance = l.colour * l.intensity;
    const float p = (e.radiance.x + e.radiance.y + e.radiance.z) / 3.f * e.area;
    power.push_back(p);
    total += p;
    lights_.push_back(e);
  }
  float acc = 0.f;
  for (size_t i = 0; i < lights_.size(); ++i) {
    lights_[i].select_pdf = total > 0.f ? power[i] / total : 1.f / static_cast<float>(lights_.size());
    acc += lights_[i].select_pdf;
    cdf_.push_back(acc);
  }
  if (!cdf_.empty()) cdf_.back() = 1.f;
}

float LightSet::total_power() const {
  float p = 0.f;
  for (const Emitter& e : lights_) p += (e.radiance.x + e.radiance.y + e.radiance.z) / 3.f * e.area * kPi;
  return p;
}

void LightSet::select_probabilities(glm::vec3 from, glm::vec3 normal, float* probs) const {
  const size_t n = lights_.size();
  float total = 0.f;
  int reachable = 0;
  for (size_t i = 0; i < n; ++i) {
    const Emitter& e = lights_[i];
    const glm::vec3 d = e.centre - from;
    const float dist = glm::length(d);
    float w = 0.f;
    // One-sided emitters: a receiver behind the light's plane gets nothing from any of it, and
    // a light whose bounding sphere lies below the receiver's plane cannot reach it.
    const bool in_front = glm::dot(-d, e.normal) > 0.f;
    const float rise = glm::dot(d, normal) + e.bound_radius;
    if (in_front && rise > 0.f && dist > 0.f) {
      const float cos_l = std::max(0.1f, glm::dot(-d, e.normal) / dist);
      const float cos_r = std::clamp(rise / dist, 0.f, 1.f);
      const float d2 = std::max(dist * dist, e.bound_radius * e.bound_radius);
      w = std::max(1e-20f, (e.radiance.x + e.radiance.y + e.radiance.z) * e.area * cos_l * cos_r / d2);
      ++reachable;
    }
    probs[i] = w;
    total += w;
  }
  for (size_t i = 0; i < n; ++i)
    probs[i] = probs[i] > 0.f ? 0.9f * probs[i] / total + 0.1f / static_cast<float>(reachable) : 0.f;
}

bool LightSet::sample(glm::vec3 from, glm::vec3 normal, float u_select, glm::vec2 u, LightSample* s) const {
  if (lights_.empty()) return false;
  if (!(glm::dot(normal, normal) > 0.f) || lights_.size() > kMaxSpatial) return sample(from, u_select, u, s);
  float probs[kMaxSpatial];
  select_probabilities(from, normal, probs);
  size_t i = 0;
  float acc = 0.f;
  for (; i + 1 < lights_.size(); ++i) {
    acc += probs[i];
    if (u_select < acc) break;
  }
  while (i > 0 && probs[i] <= 0.f) --i;  // rounding at the top end
  if (probs[i] <= 0.f) return false;
  if (!sample_point(lights_[i], from, u, s)) return false;
  s->pdf *= probs[i];
  return true;
}

bool LightSet::sample_each(size_t i, glm::vec3 from, glm::vec2 u, LightSample* s) const {
  return i < lights_.size() && sample_point(lights_[i], from, u, s);
}

bool LightSet::sample(glm::vec3 from, float u_select, glm::vec2 u, LightSample* s) const {
  if (lights_.empty()) return false;
  const size_t i = std::min<size_t>(
      static_cast<size_t>(std::upper_bound(cdf_.begin(), cdf_.end(), u_select) - cdf_.begin()),
      lights_.size() - 1);
  const Emitter& e = lights_[i];
  if (e.select_pdf <= 0.f) return false;
  if (!sample_point(e, from, u, s)) return false;
  s->pdf *= e.select_pdf;
  return true;
}

bool LightSet::sample_point(const Emitter& e, glm::vec3 from, glm::vec2 u, LightSample* s) const {
  glm::vec3 p;
  if (e.shape == Light::Shape::Rect) {
    p = e.centre + (2.f * u.x - 1.f) * e.half_u * e.axis_u + (2.f * u.y - 1.f) * e.half_v * e.axis_v;
  } else {
    const float r = e.half_u * std::sqrt(u.x), phi = 2.f * kPi * u.y;
    p = e.centre + r * std::cos(phi) * e.axis_u + r * std::sin(phi) * e.axis_v;
  }
  const glm::vec3 d = p - from;
  const float dist2 = glm::dot(d, d);
  if (dist2 <= 0.f) return false;
  const float dist = std::sqrt(dist2);
  s->wi = d / dist;
  s->distance = dist;
  const float cos_l = -glm::dot(s->wi, e.normal);
  if (cos_l <= 0.f) return false;  // one-sided: we see its back
  s->radiance = e.radiance;
  s->pdf = dist2 / (cos_l * e.area);  // area to solid angle; the caller multiplies the choice in
  return true;
}

bool LightSet::hit(const Emitter& e, const Ray& ray, float* t) const {
  const float denom = glm::dot(ray.dir, e.normal);
  if (denom >= 0.f) return false;  // parallel or from behind
  const float tt = glm::dot(e.centre - ray.origin, e.normal) / denom;
  if (tt <= 0.f) return false;
  const glm::vec3 q = ray.origin + tt * ray.dir - e.centre;
  const float a = glm::dot(q, e.axis_u), b = glm::dot(q, e.axis_v);
  if (e.shape == Light::Shape::Rect) {
    if (std::abs(a) > e.half_u || std::abs(b) > e.half_v) return false;
  } else if (a * a + b * b > e.half_u * e.half_u) {
    return false;
  }
  *t = tt;
  return true;
}

bool LightSet::intersect(const Ray& ray, float t_max, float* t, glm::vec3* radiance, float* pdf) const {
  return intersect(ray, t_max, ray.origin, glm::vec3(0.f), t, radiance, pdf);
}

bool LightSet::intersect(const Ray& ray, float t_max, glm::vec3 from, glm::vec3 normal, float* t,
                         glm::vec3* radiance, float* pdf, bool each) const {
  size_t found = lights_.size();
  float t_hit = 0.f;
  for (size_t i = 0; i < lights_.size(); ++i) {
    float tt;
    if (!hit(lights_[i], ray, &tt) || tt >= t_max) continue;
    t_max = t_hit = tt;
    found = i;
  }
  if (found == lights_.size()) return false;
  const Emitter& e = lights_[found];
  *t = t_hit;
  *radiance = e.radiance;
  // Distance from the receiver itself (the ray may start a little off it).
  const glm::vec3 q = ray.origin + t_hit * ray.dir;
  const float d2 = glm::dot(q - from, q - from);
  const float cos_l = std::abs(glm::dot(glm::normalize(q - from), e.normal));
  float choice = each ? 1.f : e.select_pdf;
  if (!each && glm::dot(normal, normal) > 0.f && lights_.size() <= kMaxSpatial) {
    float probs[kMaxSpatial];
    select_probabilities(from, normal, probs);
    choice = probs[found];
  }
  *pdf = choice * d2 / (cos_l * e.area);
  return true;
}

std::vector<Light> studio_rig(glm::vec3 c, float size) {
  const float s = size / 230.f;  // the rig is laid out for a 230 mm head and scales with it
  std::vector<Light> rig;
  Light key;
  key.shape = Light::Shape::Rect;
  key.position = c + s * glm::vec3(-420.f, 330.f, 560.f);
  key.target = c + s * glm::vec3(0.f, 10.f, 0.f);
  key.size_mm = s * glm::vec2(300.f, 380.f);  // a soft box: soft shadows, a clear catchlight
  key.colour = {1.f, 0.96f, 0.9f};
  key.intensity = 12.f;
  rig.push_back(key);
  Light fill;
  fill.shape = Light::Shape::Rect;
  fill.position = c + s * glm::vec3(620.f, 60.f, 520.f);
  fill.target = c;
  fill.size_mm = s * glm::vec2(700.f, 700.f);
  fill.colour = {0.9f, 0.95f, 1.f};
  fill.intensity = 0.7f;
  rig.push_back(fill);
  Light rim;
  rim.shape = Light::Shape::Disk;
  rim.position = c + s * glm::vec3(260.f, 380.f, -520.f);
  rim.target = c + s * glm::vec3(0.f, 40.f, 0.f);
  rim.size_mm = s * glm::vec2(220.f, 220.f);
  rim.colour = {1.f, 0.97f, 0.92f};
  rim.intensity = 14.f;
  rig.push_back(rim);
  return rig;
}

Camera default_portrait_camera(glm::vec3 c, float size, float aspect) {
  if (!(aspect > 0.f) || !(size > 0.f)) throw std::invalid_argument("portrait camera: bad size");
  Camera cam;
  cam.focal_mm = 85.f;
  cam.sensor_width_mm = 36.f;
  const float sensor_h = cam.sensor_width_mm / aspect;
  // The subject fills ~85 % of the frame height (or width, whichever is tighter).
  const float extent = std::min(sensor_h, cam.sensor_width_mm);
  const float distance = cam.focal_mm * size / (0.85f * extent);
  cam.target = c;
  cam.position = c + glm::vec3(0.f, 0.04f * size, distance);
  cam.up = {0.f, 1.f, 0.f};
  return cam;
}

}  // namespace mien::render
