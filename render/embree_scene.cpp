#include "render/embree_scene.h"

#include <cmath>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>

namespace mien::render {

glm::vec3 surface_gradient(glm::vec3 e1, glm::vec3 e2, float d1, float d2) {
  const float a11 = glm::dot(e1, e1), a12 = glm::dot(e1, e2), a22 = glm::dot(e2, e2);
  const float det = a11 * a22 - a12 * a12;
  if (std::abs(det) < 1e-20f) return glm::vec3(0.f);
  const float s = (d1 * a22 - d2 * a12) / det, t = (a11 * d2 - a12 * d1) / det;
  return s * e1 + t * e2;
}

void check_mesh(const surface::RefinedMesh& m, size_t index) {
  const std::string who = "refined mesh " + std::to_string(index) + ": ";
  if (m.indices.size() % 3 != 0) throw std::invalid_argument(who + "index count not a multiple of 3");
  for (std::uint32_t i : m.indices)
    if (i >= m.P.size()) throw std::invalid_argument(who + "index out of range");
  if (!m.N.empty() && m.N.size() != m.P.size()) throw std::invalid_argument(who + "N size mismatch");
  if (!m.uv.empty() && m.uv.size() != m.P.size()) throw std::invalid_argument(who + "uv size mismatch");
  if (!m.Pref.empty() && m.Pref.size() != m.P.size())
    throw std::invalid_argument(who + "Pref size mismatch");
  if (!m.wrinkle.empty() && m.wrinkle.size() != m.P.size())
    throw std::invalid_argument(who + "wrinkle size mismatch");
  if (!m.crease.empty() && m.crease.size() != m.P.size())
    throw std::invalid_argument(who + "crease size mismatch");
  if (m.tri_parts.size() != m.triangle_count())
    throw std::invalid_argument(who + "tri_parts size mismatch");
  for (surface::Part part : m.tri_parts)
    if (static_cast<unsigned>(part) >= static_cast<unsigned>(surface::Part::Count))
      throw std::invalid_argument(who + "unknown part tag");
  for (const glm::vec3& p : m.P)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw std::invalid_argument(who + "non-finite position");
}

namespace {
// The tissue of a part: 0 skin, 1 eye, 2 teeth, 3 mouth (embree_scene.h).
int walk_tissue(surface::Part part) {
  using P = surface::Part;
  switch (part) {
    case P::Skin: case P::Lips: case P::Scalp: case P::Brow: case P::Lash: return 0;
    case P::Sclera: case P::Iris: case P::Pupil: case P::Cornea: return 1;
    case P::Teeth: return 2;
    case P::Gums: case P::Tongue: case P::MouthCavity: return 3;
    case P::Count: break;
  }
  return 0;
}
}  // namespace

EmbreeScene::EmbreeScene(const Scene& scene, bool high_quality) : meshes_(&scene.meshes) {
  device_ = rtcNewDevice(nullptr);
  if (!device_) throw std::runtime_error("embree: cannot create device");
  scene_ = rtcNewScene(device_);
  rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene_, high_quality ? RTC_BUILD_QUALITY_HIGH : RTC_BUILD_QUALITY_MEDIUM);

  // Each geometry is an Embree quad mesh: two triangles of a subdivided quad (consecutive, sharing
  // their first-to-last diagonal: (a,b,c), (a,c,d)) become one quad (b,c,d,a), which Embree splits
  // along the same diagonal, so the surface is exactly the triangles'; any other triangle is a
  // quad with its last vertex repeated (Embree's documented encoding). Quads halve the primitive
  // count and Embree intersects them in fours, faster than the same surface as triangles.
  auto add_triangles = [&](int mesh_index, const surface::RefinedMesh& m,
                           const std::vector<std::uint32_t>& tris, unsigned mask) {
    if (tris.empty()) return;
    const auto corner = [&](std::uint32_t t, int k) { return m.indices[t * 3 + static_cast<size_t>(k)]; };
    std::vector<std::uint32_t> pair_of;  // 2 per quad: its triangles, the second kNoTriangle
    std::vector<std::uint32_t> quads;    // 4 per quad
    for (size_t i = 0; i < tris.size(); ++i) {
      const std::uint32_t t = tris[i];
      const std::uint32_t a = corner(t, 0), b = corner(t, 1), c = corner(t, 2);
      if (i + 1 < tris.size() && corner(tris[i + 1], 0) == a && corner(tris[i + 1], 1) == c) {
        quads.insert(quads.end(), {b, c, corner(tris[i + 1], 2), a});
        pair_of.insert(pair_of.end(), {t, tris[i + 1]});
        ++i;
      } else {
        quads.insert(quads.end(), {a, b, c, c});
        pair_of.insert(pair_of.end(), {t, kNoTriangle});
      }
    }
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_QUAD);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0,
                                                          RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                          m.P.size()));
    std::memcpy(v, m.P.data(), m.P.size() * sizeof(glm::vec3));
    auto* idx = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4, 4 * sizeof(std::uint32_t), quads.size() / 4));
    std::memcpy(idx, quads.data(), quads.size() * sizeof(std::uint32_t));
    rtcSetGeometryMask(g, mask);
    if (high_quality) rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_HIGH);
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(scene_, g);
    rtcReleaseGeometry(g);
    if (geometries_.size() <= id) geometries_.resize(id + 1);
    geometries_[id].mesh = mesh_index;
    geometries_[id].walk = mask & ~(kMaskVisible | kMaskShadow | kMaskSurface);
    geometries_[id].tris = std::move(pair_of);
    triangles_ += tris.size();
  };

  // Walk bodies: a mask bit per (mesh, tissue) in mesh order; past the last bit a tissue's
  // bodies share the bit of its first.
  std::map<int, unsigned> first_bit;  // tissue -> the bit of its first body
  unsigned next_bit = kMaskFirstWalk;
  for (size_t mi = 0; mi < scene.meshes.size(); ++mi) {
    const surface::RefinedMesh& m = scene.meshes[mi];
    check_mesh(m, mi);
    for (const glm::vec3& p : m.P) { lo_ = glm::min(lo_, p); hi_ = glm::max(hi_, p); }
    std::map<int, unsigned> body;  // tissue -> this mesh's bit
    for (surface::Part part : m.tri_parts) {
      const int tissue = walk_tissue(part);
      if (body.count(tissue)) continue;
      const unsigned bit = next_bit != 0u       ? next_bit
                           : first_bit.count(tissue) ? first_bit.at(tissue)
                                                     : 1u << 31;
      if (next_bit != 0u) next_bit <<= 1;
      body[tissue] = bit;
      first_bit.try_emplace(tissue, bit);
    }
    // One geometry per walk body (and the cornea apart: shadow rays ignore it).
    std::map<unsigned, std::vector<std::uint32_t>> groups;
    for (std::uint32_t t = 0; t < m.triangle_count(); ++t) {
      const surface::Part part = m.tri_parts[t];
      const unsigned shadow = part == surface::Part::Cornea ? 0u : kMaskShadow;
      groups[kMaskVisible | kMaskSurface | shadow | body.at(walk_tissue(part))].push_back(t);
    }
    for (const auto& [mask, tris] : groups) add_triangles(static_cast<int>(mi), m, tris, mask);
  }

  if (scene.brows_as_curves) hair_ = grow_hair(scene.meshes, scene.skin);
  if (!hair_.segments.empty()) {
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_ROUND_LINEAR_CURVE);
    auto* v = static_cast<glm::vec4*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, sizeof(glm::vec4), hair_.vertices.size()));
    std::memcpy(v, hair_.vertices.data(), hair_.vertices.size() * sizeof(glm::vec4));
    auto* idx = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT, sizeof(std::uint32_t), hair_.segments.size()));
    std::memcpy(idx, hair_.segments.data(), hair_.segments.size() * sizeof(std::uint32_t));
    rtcSetGeometryMask(g, kMaskVisible | kMaskShadow);
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(scene_, g);
    rtcReleaseGeometry(g);
    if (geometries_.size() <= id) geometries_.resize(id + 1);
    geometries_[id].mesh = -1;
  }
  rtcCommitScene(scene_);
  if (rtcGetDeviceError(device_) != RTC_ERROR_NONE) throw std::runtime_error("embree: scene build failed");
}

EmbreeScene::~EmbreeScene() {
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

namespace {
RTCRayHit make_rayhit(const Ray& r, float t_near, float t_far, unsigned mask) {
  RTCRayHit rh;
  rh.ray.org_x = r.origin.x; rh.ray.org_y = r.origin.y; rh.ray.org_z = r.origin.z;
  rh.ray.dir_x = r.dir.x; rh.ray.dir_y = r.dir.y; rh.ray.dir_z = r.dir.z;
  rh.ray.tnear = t_near; rh.ray.tfar = t_far;
  rh.ray.time = 0.f; rh.ray.mask = mask; rh.ray.id = 0; rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}
}  // namespace

bool EmbreeScene::intersect(const Ray& ray, float t_near, float t_far, SurfaceHit* hit,
                            bool coherent, unsigned mask) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  RTCRayHit rh = make_rayhit(ray, t_near, t_far, mask);
  rtcIntersect1(scene_, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;

  SurfaceHit& h = *hit;
  h = SurfaceHit{};
  h.t = rh.ray.tfar;
  h.p = ray.origin + ray.dir * h.t;
  glm::vec3 ng(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  const float len = glm::length(ng);
  ng = len > 0.f ? ng / len : -ray.dir;
  h.ng = ng;
  const Geometry& g = geometries_[rh.hit.geomID];
  h.walk = g.walk;
  if (g.mesh < 0) {  // hair
    const std::uint32_t seg = rh.hit.primID;
    const glm::vec3 a(hair_.vertices[hair_.segments[seg]]), b(hair_.vertices[hair_.segments[seg] + 1]);
    h.hair = true;
    h.hair_tangent = glm::normalize(b - a);
    h.part = hair_.segment_part[seg];
    h.ns = ng;
    h.pref = h.p;
    h.uv = {static_cast<float>(hair_.strand_of_segment[seg] % 65521u) / 65521.f, 0.f};  // per strand, for greying
    return true;
  }
  const surface::RefinedMesh& m = (*meshes_)[static_cast<size_t>(g.mesh)];
  // Back from the quad's (u, v) to the hit triangle and its barycentrics (w, u, v) of corners
  // (i0, i1, i2): the quad (b,c,d,a) of triangles (a,b,c), (a,c,d) is Embree's pair (v0,v1,v3),
  // (v2,v3,v1), parametrised p = v0 + u (v1 - v0) + v (v3 - v0) on the first and
  // p = v2 + (1 - u) (v3 - v2) + (1 - v) (v1 - v2) on the second (u + v > 1).
  const std::uint32_t second = g.tris[2 * size_t{rh.hit.primID} + 1];
  std::uint32_t tri;
  float u, v, w;
  if (second == kNoTriangle) {  // (a,b,c,c)
    tri = g.tris[2 * size_t{rh.hit.primID}];
    u = rh.hit.u; v = rh.hit.v; w = 1.f - u - v;
  } else if (rh.hit.u + rh.hit.v <= 1.f) {  // (a,b,c): a = v3, b = v0, c = v1
    tri = g.tris[2 * size_t{rh.hit.primID}];
    w = rh.hit.v; u = 1.f - rh.hit.u - rh.hit.v; v = rh.hit.u;
  } else {  // (a,c,d): a = v3, c = v1, d = v2
    tri = second;
    w = 1.f - rh.hit.u; u = 1.f - rh.hit.v; v = rh.hit.u + rh.hit.v - 1.f;
  }
  const std::uint32_t i0 = m.indices[tri * 3], i1 = m.indices[tri * 3 + 1], i2 = m.indices[tri * 3 + 2];
  h.part = m.tri_parts[tri];
  if (!m.N.empty()) {
    const glm::vec3 n = w * m.N[i0] + u * m.N[i1] + v * m.N[i2];
    const float nl = glm::length(n);
    h.ns = nl > 0.f ? n / nl : ng;
  } else {
    h.ns = ng;
  }
  if (!m.uv.empty()) h.uv = w * m.uv[i0] + u * m.uv[i1] + v * m.uv[i2];
  h.e1 = m.P[i1] - m.P[i0];
  h.e2 = m.P[i2] - m.P[i0];
  if (!m.Pref.empty()) {
    h.pref = w * m.Pref[i0] + u * m.Pref[i1] + v * m.Pref[i2];
    h.e1_rest = m.Pref[i1] - m.Pref[i0];
    h.e2_rest = m.Pref[i2] - m.Pref[i0];
  } else {
    h.pref = h.p;
    h.e1_rest = h.e1;
    h.e2_rest = h.e2;
  }
  if (!m.wrinkle.empty()) {
    h.wrinkle = w * m.wrinkle[i0] + u * m.wrinkle[i1] + v * m.wrinkle[i2];
    h.wrinkle_gradient = surface_gradient(h.e1, h.e2, m.wrinkle[i1] - m.wrinkle[i0],
                                          m.wrinkle[i2] - m.wrinkle[i0]);
  }
  if (!m.crease.empty()) h.crease = w * m.crease[i0] + u * m.crease[i1] + v * m.crease[i2];
  return true;
}

bool EmbreeScene::occluded(const Ray& ray, float t_near, float t_far) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  RTCRay r = make_rayhit(ray, t_near, t_far, kMaskShadow).ray;
  rtcOccluded1(scene_, &ctx, &r);
  return r.tfar < 0.f;
}

}  // namespace mien::render
