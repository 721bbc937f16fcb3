#include "render/hair.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>

#include "core/math.h"
#include "render/sampler.h"

namespace mien::render {
namespace {

constexpr int kSegments = 4;

// Carries a rest-space direction through a triangle's deformation (rest edges -> current edges).
glm::vec3 carry_direction(glm::vec3 dir_rest, const glm::vec3 rest[3], const glm::vec3 cur[3]) {
  const glm::vec3 e1 = rest[1] - rest[0], e2 = rest[2] - rest[0];
  const float a11 = glm::dot(e1, e1), a12 = glm::dot(e1, e2), a22 = glm::dot(e2, e2);
  const float det = a11 * a22 - a12 * a12;
  if (std::abs(det) < 1e-12f) return dir_rest;
  const float b1 = glm::dot(dir_rest, e1), b2 = glm::dot(dir_rest, e2);
  const float s = (b1 * a22 - b2 * a12) / det, t = (a11 * b2 - a12 * b1) / det;
  const glm::vec3 d = s * (cur[1] - cur[0]) + t * (cur[2] - cur[0]);
  return glm::length(d) > 1e-9f ? glm::normalize(d) : dir_rest;
}

// The boundary edges of the region of `part`'s triangles (an edge of one such triangle only),
// each as its two vertices and that triangle, in a fixed order (sorted by vertex).
struct BoundaryEdge {
  std::uint32_t v0, v1;
  size_t tri;
};
std::vector<BoundaryEdge> region_boundary(const surface::RefinedMesh& mesh, surface::Part part) {
  auto key = [](std::uint32_t a, std::uint32_t b) { return (std::uint64_t{std::min(a, b)} << 32) | std::max(a, b); };
  std::unordered_map<std::uint64_t, std::int64_t> edges;  // the triangle, -1 once a second one shares it
  for (size_t tri = 0; tri < std::min(mesh.triangle_count(), mesh.tri_parts.size()); ++tri) {
    if (mesh.tri_parts[tri] != part) continue;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = mesh.indices[tri * 3 + static_cast<size_t>(k)], b = mesh.indices[tri * 3 + static_cast<size_t>((k + 1) % 3)];
      auto [it, fresh] = edges.try_emplace(key(a, b), static_cast<std::int64_t>(tri));
      if (!fresh) it->second = -1;
    }
  }
  std::vector<BoundaryEdge> out;
  for (const auto& [e, tri] : edges)
    if (tri >= 0) out.push_back({static_cast<std::uint32_t>(e >> 32), static_cast<std::uint32_t>(e & 0xffffffffu), static_cast<size_t>(tri)});
  std::sort(out.begin(), out.end(), [](const BoundaryEdge& a, const BoundaryEdge& b) { return a.v0 != b.v0 ? a.v0 < b.v0 : a.v1 < b.v1; });
  return out;
}

}  // namespace

BrowOutline::BrowOutline(const surface::RefinedMesh& mesh) {
  const auto& rest = mesh.Pref.size() == mesh.P.size() ? mesh.Pref : mesh.P;
  for (Side& sd : side_) sd.lo.assign(kBins, 1e9f), sd.hi.assign(kBins, -1e9f);
  for (int pass = 0; pass < 2; ++pass)
    for (size_t tri = 0; tri < mesh.triangle_count() && tri < mesh.tri_parts.size(); ++tri) {
      if (mesh.tri_parts[tri] != surface::Part::Brow) continue;
      for (int k = 0; k < 3; ++k) {
        const glm::vec3 p = rest[mesh.indices[tri * 3 + static_cast<size_t>(k)]];
        Side& sd = side_[p.x >= 0.f ? 0 : 1];
        const float ax = std::abs(p.x);
        if (pass == 0) {
          sd.x0 = std::min(sd.x0, ax), sd.x1 = std::max(sd.x1, ax);
        } else {
          const size_t b = static_cast<size_t>(sd.bin(ax));
          sd.lo[b] = std::min(sd.lo[b], p.y), sd.hi[b] = std::max(sd.hi[b], p.y);
        }
      }
    }
  // Each side's distance to the region's edge on a grid of kCellMm over its bounds (|x|, y).
  std::vector<glm::vec2> edge[2];
  for (const BoundaryEdge& e : region_boundary(mesh, surface::Part::Brow))
    for (const glm::vec3& p : {rest[e.v0], 0.5f * (rest[e.v0] + rest[e.v1])}) edge[p.x >= 0.f ? 0 : 1].emplace_back(std::abs(p.x), p.y);
  for (int k = 0; k < 2; ++k) {
    Side& sd = side_[k];
    if (!(sd.x1 > sd.x0) || edge[k].empty()) continue;
    float y0 = 1e9f, y1 = -1e9f;
    for (int b = 0; b < kBins; ++b)
      if (sd.hi[static_cast<size_t>(b)] >= sd.lo[static_cast<size_t>(b)])
        y0 = std::min(y0, sd.lo[static_cast<size_t>(b)]), y1 = std::max(y1, sd.hi[static_cast<size_t>(b)]);
    sd.grid0 = glm::vec2(sd.x0 - kCellMm, y0 - kCellMm);
    sd.nx = static_cast<int>(std::ceil((sd.x1 - sd.x0) / kCellMm)) + 3;
    sd.ny = static_cast<int>(std::ceil((y1 - y0) / kCellMm)) + 3;
    sd.edge_distance.resize(static_cast<size_t>(sd.nx) * static_cast<size_t>(sd.ny));
    for (int j = 0; j < sd.ny; ++j)
      for (int i = 0; i < sd.nx; ++i) {
        const glm::vec2 q = sd.grid0 + kCellMm * glm::vec2(static_cast<float>(i), static_cast<float>(j));
        float d2 = std::numeric_limits<float>::infinity();
        for (const glm::vec2& e : edge[k]) d2 = std::min(d2, glm::dot(q - e, q - e));
        sd.edge_distance[static_cast<size_t>(j * sd.nx + i)] = std::sqrt(d2);
      }
  }
}

float BrowOutline::Side::distance_to_edge(float ax, float y) const {
  if (edge_distance.empty()) return 1e9f;
  const float fx = std::clamp((ax - grid0.x) / kCellMm, 0.f, static_cast<float>(nx - 1) - 1e-3f);
  const float fy = std::clamp((y - grid0.y) / kCellMm, 0.f, static_cast<float>(ny - 1) - 1e-3f);
  const int i = static_cast<int>(fx), j = static_cast<int>(fy);
  const float tx = fx - static_cast<float>(i), ty = fy - static_cast<float>(j);
  auto at = [&](int a, int b) { return edge_distance[static_cast<size_t>(b * nx + a)]; };
  return (1.f - ty) * ((1.f - tx) * at(i, j) + tx * at(i + 1, j)) + ty * ((1.f - tx) * at(i, j + 1) + tx * at(i + 1, j + 1));
}

int BrowOutline::Side::bin(float ax) const {
  return std::clamp(static_cast<int>((ax - x0) / std::max(x1 - x0, 1e-6f) * kBins), 0, kBins - 1);
}

float BrowOutline::density(glm::vec3 p) const {
  const Side& sd = side_[p.x >= 0.f ? 0 : 1];
  if (!(sd.x1 > sd.x0)) return 1.f;
  const size_t b = static_cast<size_t>(sd.bin(std::abs(p.x)));
  if (!(sd.hi[b] > sd.lo[b])) return 1.f;
  const float u = std::clamp((std::abs(p.x) - sd.x0) / (sd.x1 - sd.x0), 0.f, 1.f);
  const float v = std::clamp((p.y - sd.lo[b]) / (sd.hi[b] - sd.lo[b]), 0.f, 1.f);
  return smoothstep(0.f, 0.2f, v) * smoothstep(0.f, 0.33f, 1.f - v) * smoothstep(0.f, 0.1f, u) *
         (1.f - 0.5f * smoothstep(0.6f, 1.f, u)) * smoothstep(0.f, kEdgeFadeMm, sd.distance_to_edge(std::abs(p.x), p.y));
}

LashBand::LashBand(const std::vector<surface::RefinedMesh>& meshes, size_t m) {
  const surface::RefinedMesh& mesh = meshes[m];
  const auto& rest = mesh.Pref.size() == mesh.P.size() ? mesh.Pref : mesh.P;
  const size_t tris = std::min(mesh.triangle_count(), mesh.tri_parts.size());
  auto lash = [&](size_t tri) { return mesh.tri_parts[tri] == surface::Part::Lash; };
  auto corner = [&](size_t tri, int k) { return mesh.indices[tri * 3 + static_cast<size_t>(k)]; };
  // The centre: each eye's iris and pupil, else the side's Lash triangles.
  glm::vec2 sum[2][2] = {};
  int count[2][2] = {};  // [eye / band][side]
  for (size_t e = 0; e < meshes.size(); ++e) {
    const surface::RefinedMesh& em = meshes[e];
    const auto& er = em.Pref.size() == em.P.size() ? em.Pref : em.P;
    for (size_t tri = 0; tri < em.triangle_count() && tri < em.tri_parts.size(); ++tri) {
      const surface::Part part = em.tri_parts[tri];
      const int kind = part == surface::Part::Iris || part == surface::Part::Pupil ? 0
                       : (e == m && part == surface::Part::Lash) ? 1 : -1;
      if (kind < 0) continue;
      const glm::vec3 c = (er[em.indices[tri * 3]] + er[em.indices[tri * 3 + 1]] + er[em.indices[tri * 3 + 2]]) / 3.f;
      sum[kind][c.x >= 0.f ? 0 : 1] += glm::vec2(c.x, c.y);
      ++count[kind][c.x >= 0.f ? 0 : 1];
    }
  }
  for (int k = 0; k < 2; ++k)
    for (int kind : {1, 0})
      if (count[kind][k]) side_[k].c = sum[kind][k] / static_cast<float>(count[kind][k]);
  // An edge of the Lash region's boundary is on the margin when the way out of the region across
  // it (from its triangle's centroid to the edge, square to the edge) heads towards the eye's
  // centre, within 60 degrees in x, y.
  for (const BoundaryEdge& e : region_boundary(mesh, surface::Part::Lash)) {
    const glm::vec3 mid = 0.5f * (rest[e.v0] + rest[e.v1]);
    const int k = mid.x >= 0.f ? 0 : 1;
    const glm::vec3 tc = (rest[corner(e.tri, 0)] + rest[corner(e.tri, 1)] + rest[corner(e.tri, 2)]) / 3.f;
    const glm::vec3 along = glm::normalize(rest[e.v1] - rest[e.v0]);
    glm::vec3 out = mid - tc;
    out -= glm::dot(out, along) * along;
    const glm::vec2 o(out.x, out.y), in = side_[k].c - glm::vec2(mid.x, mid.y);
    if (!(glm::dot(o, in) > 0.5f * glm::length(o) * glm::length(in))) continue;
    side_[k].margin.push_back(rest[e.v0]);
    side_[k].margin.push_back(rest[e.v1]);
  }
  for (Side& sd : side_) {  // (sorted, so the margin does not depend on the hash map's order)
    std::sort(sd.margin.begin(), sd.margin.end(), [](glm::vec3 a, glm::vec3 b) {
      return a.x != b.x ? a.x < b.x : (a.y != b.y ? a.y < b.y : a.z < b.z);
    });
    sd.margin.erase(std::unique(sd.margin.begin(), sd.margin.end()), sd.margin.end());
  }
  // The boost: each side's Lash area over its area weighted by the share kept.
  double area[2] = {0, 0}, kept[2] = {0, 0};
  for (size_t tri = 0; tri < tris; ++tri) {
    if (!lash(tri)) continue;
    const glm::vec3 a = rest[corner(tri, 0)], b = rest[corner(tri, 1)], c = rest[corner(tri, 2)];
    const double ar = 0.5 * glm::length(glm::cross(b - a, c - a));
    const int k = (a + b + c).x >= 0.f ? 0 : 1;
    area[k] += ar;
    // The share kept over the triangle, at the centroids of its n x n even split (n from the
    // triangle's size against the rows' width).
    const int n = std::clamp(static_cast<int>(std::ceil(std::sqrt(ar) / (0.25 * kRowsMm))), 1, 16);
    double share = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j)
        for (float o : {1.f / 3.f, 2.f / 3.f}) {
          if (o > 0.5f && i + j == n - 1) continue;  // the inverted sub-triangles number one row fewer
          const float u = (static_cast<float>(i) + o) / static_cast<float>(n), v = (static_cast<float>(j) + o) / static_cast<float>(n);
          share += root_density(margin_distance(a + u * (b - a) + v * (c - a)));
        }
    kept[k] += ar * share / (static_cast<double>(n) * n);
  }
  for (int k = 0; k < 2; ++k) side_[k].boost = kept[k] > 0 ? static_cast<float>(area[k] / kept[k]) : 1.f;
}

float LashBand::margin_distance(glm::vec3 p) const {
  const Side& sd = side_[p.x >= 0.f ? 0 : 1];
  if (sd.margin.empty()) return 0.f;  // no margin found: the whole strip grows lashes
  float d2 = std::numeric_limits<float>::infinity();
  for (const glm::vec3& q : sd.margin) d2 = std::min(d2, glm::dot(p - q, p - q));
  return std::sqrt(d2);
}

float LashBand::root_density(float distance_mm) { return 1.f - smoothstep(0.6f * kRowsMm, kRowsMm, distance_mm); }

HairCurves grow_hair(const std::vector<surface::RefinedMesh>& meshes, const SkinParams& hp) {
  HairCurves out;
  for (size_t m = 0; m < meshes.size(); ++m) {
    const surface::RefinedMesh& mesh = meshes[m];
    const bool has_pref = mesh.Pref.size() == mesh.P.size();
    const auto& rest_p = has_pref ? mesh.Pref : mesh.P;
    const BrowOutline outline(mesh);
    const LashBand band(meshes, m);
    for (size_t tri = 0; tri < mesh.triangle_count() && tri < mesh.tri_parts.size(); ++tri) {
      const surface::Part part = mesh.tri_parts[tri];
      if (part != surface::Part::Brow && part != surface::Part::Lash) continue;
      const bool brow = part == surface::Part::Brow;
      glm::vec3 cur[3], rest[3];
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t vi = mesh.indices[tri * 3 + static_cast<size_t>(k)];
        cur[k] = mesh.P[vi];
        rest[k] = has_pref ? mesh.Pref[vi] : mesh.P[vi];
      }
      const float area = 0.5f * glm::length(glm::cross(rest[1] - rest[0], rest[2] - rest[0]));
      const float density = brow ? hp.brow_density_per_mm2 : hp.lash_density_per_mm2 * band.boost(rest[0].x + rest[1].x + rest[2].x);
      Rng rng(hash_words(0xb40f, m, tri));
      const float expected = area * density;
      int count = static_cast<int>(expected);
      if (rng.next_float() < expected - static_cast<float>(count)) ++count;
      glm::vec3 n_cur = glm::cross(cur[1] - cur[0], cur[2] - cur[0]);
      if (glm::length(n_cur) < 1e-12f) continue;
      n_cur = glm::normalize(n_cur);
      glm::vec3 n_rest = glm::normalize(glm::cross(rest[1] - rest[0], rest[2] - rest[0]));
      // Orient the face normal outwards (towards +Z, the face's front) in rest space.
      if (n_rest.z < 0.f) { n_rest = -n_rest; n_cur = -n_cur; }
      for (int h = 0; h < count; ++h) {
        float b1 = rng.next_float(), b2 = rng.next_float();
        if (b1 + b2 > 1.f) { b1 = 1.f - b1; b2 = 1.f - b2; }
        const float b0 = 1.f - b1 - b2;
        const glm::vec3 root_rest = b0 * rest[0] + b1 * rest[1] + b2 * rest[2];
        const glm::vec3 root = b0 * cur[0] + b1 * cur[1] + b2 * cur[2];
        // Brows thin out towards their outline instead of stopping at the tagged faces' edge.
        if (brow && rng.next_float() >= outline.density(root_rest)) continue;
        // Lashes grow in rows at the lid margin, not over the whole band.
        if (!brow && rng.next_float() >= LashBand::root_density(band.margin_distance(root_rest))) continue;
        // A rest-space direction carried to the current pose: its part along the triangle
        // through the triangle's deformation, its part along the normal by the normal.
        auto carry = [&](glm::vec3 d_rest) {
          const float dn = glm::dot(d_rest, n_rest);
          const glm::vec3 t = d_rest - dn * n_rest;
          const float tl = glm::length(t);
          const glm::vec3 d = (tl > 1e-6f ? tl * carry_direction(t / tl, rest, cur) : glm::vec3(0.f)) + dn * n_cur;
          return glm::length(d) > 1e-9f ? glm::normalize(d) : n_cur;
        };
        const float side = root_rest.x >= 0.f ? 1.f : -1.f;
        const float jitter = rng.next_float() - 0.5f;
        const float jitter2 = rng.next_float() - 0.5f;
        float length = (brow ? hp.brow_length_mm : hp.lash_length_mm) * (0.7f + 0.6f * rng.next_float());
        glm::vec3 dir, bend;  // the start direction and the one the hair bends towards
        float curl;
        if (brow) {
          // Brows sweep outwards (towards the temple) along the skin, rise at the medial end,
          // and bend onto the skin.
          const glm::vec3 along_rest(side, 0.35f + 0.5f * jitter, 0.f);
          glm::vec3 tangent_rest = along_rest - glm::dot(along_rest, n_rest) * n_rest;
          if (glm::length(tangent_rest) < 1e-6f) tangent_rest = rest[1] - rest[0];
          dir = carry(glm::normalize(tangent_rest) + 0.35f * n_rest);
          bend = n_cur;
          curl = -0.25f;
        } else {
          // Lashes leave the lid margin forwards (along the line of sight, +Z in rest space),
          // tilted a little up (upper) or down (lower), fanned out from the eye's centre, and
          // curl up or down towards their tips: from the front an upper lash shows as a short
          // dark stroke above the margin, not a hair lying up the lid. Upper lashes 8-12 mm,
          // lower ones shorter, 6-8 mm (about 0.7 of the upper; the lids' lashes in anatomy
          // texts); in a study of 50 Japanese adults 7.3-7.5 mm and 5.0-5.6 mm.
          const glm::vec2 c = band.centre(root_rest.x);
          const float up = root_rest.y >= c.y ? 1.f : -1.f;
          glm::vec2 fan(root_rest.x - c.x, root_rest.y - c.y);
          fan = glm::length(fan) > 1e-6f ? glm::normalize(fan) : glm::vec2(side, 0.f);
          const float tilt = (up > 0.f ? 0.25f : 0.2f) + 0.15f * jitter2;  // tan of the tilt off forward
          dir = carry(glm::normalize(glm::vec3(0.3f * fan.x + 0.1f * jitter, up * tilt, 1.f)));
          bend = carry(glm::vec3(0.f, up, 0.f));
          curl = up > 0.f ? 1.0f : 0.7f;
          if (up < 0.f) length *= 0.7f;
        }
        const float radius = brow ? hp.brow_radius_mm : hp.lash_radius_mm;
        const std::uint32_t first = static_cast<std::uint32_t>(out.vertices.size());
        glm::vec3 p = root - n_cur * (0.5f * radius);  // start just under the skin
        for (int k = 0; k <= kSegments; ++k) {
          const float taper = 1.f - 0.7f * static_cast<float>(k) / kSegments;
          out.vertices.emplace_back(p, radius * taper);
          p += dir * (length / kSegments);
          dir = glm::normalize(dir + curl * (1.f / kSegments) * bend);
        }
        for (int k = 0; k < kSegments; ++k) {
          out.segments.push_back(first + static_cast<std::uint32_t>(k));
          out.segment_part.push_back(part);
          out.strand_of_segment.push_back(static_cast<std::uint32_t>(out.strand_count));
        }
        ++out.strand_count;
      }
    }
  }
  return out;
}

}  // namespace mien::render
