#include "render/displacement.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include <glm/geometric.hpp>

namespace mien::render {

namespace {

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

// Appends the midpoint of vertices a and b (every attribute interpolated) and returns its index.
std::uint32_t midpoint(surface::RefinedMesh& m, std::uint32_t a, std::uint32_t b) {
  const auto n = static_cast<std::uint32_t>(m.P.size());
  m.P.push_back(0.5f * (m.P[a] + m.P[b]));
  if (!m.N.empty()) {
    const glm::vec3 s = m.N[a] + m.N[b];
    m.N.push_back(glm::length(s) > 0.f ? glm::normalize(s) : m.N[a]);
  }
  if (!m.uv.empty()) m.uv.push_back(0.5f * (m.uv[a] + m.uv[b]));
  if (!m.Pref.empty()) m.Pref.push_back(0.5f * (m.Pref[a] + m.Pref[b]));
  if (!m.wrinkle.empty()) m.wrinkle.push_back(0.5f * (m.wrinkle[a] + m.wrinkle[b]));
  if (!m.crease.empty()) m.crease.push_back(0.5f * (m.crease[a] + m.crease[b]));
  return n;
}

}  // namespace

DisplacementStats displace_fine_lines(surface::RefinedMesh& m, const FineLines& lines, float max_edge_mm, int max_levels) {
  DisplacementStats st;
  st.triangles_before = st.triangles_after = m.triangle_count();
  st.vertices_after = m.P.size();
  if (lines.empty() || m.indices.empty()) return st;
  const auto t0 = std::chrono::steady_clock::now();
  const size_t v_before = m.P.size(), t_before = m.triangle_count();
  auto rest = [&](std::uint32_t v) { return m.Pref.size() == m.P.size() ? m.Pref[v] : m.P[v]; };

  std::vector<char> patch(m.P.size(), 0);  // vertices of the refined patch
  for (int level = 0; level < max_levels; ++level) {
    const size_t nt = m.triangle_count();
    std::vector<char> split(nt, 0);
    size_t any = 0;
    for (size_t t = 0; t < nt; ++t) {
      if (t < m.tri_parts.size() && m.tri_parts[t] != surface::Part::Skin) continue;
      const std::uint32_t* i = &m.indices[t * 3];
      const glm::vec3 a = rest(i[0]), b = rest(i[1]), c = rest(i[2]);
      const float e = std::max({glm::length(a - b), glm::length(b - c), glm::length(c - a)});
      if (e <= max_edge_mm) continue;
      const glm::vec3 g = (a + b + c) / 3.f;
      const float reach = std::max({glm::length(a - g), glm::length(b - g), glm::length(c - g)});
      if (!lines.near_line(g, reach)) continue;
      split[t] = 1;
      ++any;
    }
    if (!any) break;
    patch.resize(m.P.size(), 0);
    // Vertices of the triangles to split: only an edge between two of them can have a midpoint,
    // so a triangle with fewer than two skips the hash lookups (the same result, far fewer probes).
    std::vector<char> on_split(m.P.size(), 0);
    for (size_t t = 0; t < nt; ++t)
      if (split[t])
        for (int k = 0; k < 3; ++k) on_split[m.indices[t * 3 + k]] = 1;
    std::unordered_map<std::uint64_t, std::uint32_t> mid;
    mid.reserve(any * 3);
    for (size_t t = 0; t < nt; ++t)
      if (split[t])
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t a = m.indices[t * 3 + k], b = m.indices[t * 3 + (k + 1) % 3];
          const auto key = edge_key(a, b);
          if (!mid.count(key)) mid.emplace(key, midpoint(m, a, b));
        }
    patch.resize(m.P.size(), 1);  // every new vertex is in the patch
    std::vector<std::uint32_t> idx;
    std::vector<surface::Part> parts;
    idx.reserve(m.indices.size() + any * 9);
    parts.reserve(nt + any * 3);
    auto emit = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, surface::Part p) {
      idx.insert(idx.end(), {a, b, c});
      parts.push_back(p);
    };
    for (size_t t = 0; t < nt; ++t) {
      const std::uint32_t v[3] = {m.indices[t * 3], m.indices[t * 3 + 1], m.indices[t * 3 + 2]};
      const surface::Part p = t < m.tri_parts.size() ? m.tri_parts[t] : surface::Part::Skin;
      std::uint32_t e[3];
      bool has[3];
      int n = 0;
      if (on_split[v[0]] + on_split[v[1]] + on_split[v[2]] < 2) {
        has[0] = has[1] = has[2] = false;
        e[0] = e[1] = e[2] = 0u;
      } else {
        for (int k = 0; k < 3; ++k) {
          const auto it = mid.find(edge_key(v[k], v[(k + 1) % 3]));
          has[k] = it != mid.end();
          e[k] = has[k] ? it->second : 0u;
          n += has[k];
        }
      }
      if (n == 0) {
        emit(v[0], v[1], v[2], p);
      } else if (n == 3) {
        emit(v[0], e[0], e[2], p);
        emit(e[0], v[1], e[1], p);
        emit(e[2], e[1], v[2], p);
        emit(e[0], e[1], e[2], p);
      } else if (n == 1) {
        const int k = has[0] ? 0 : has[1] ? 1 : 2;  // edge v[k] -> v[k+1] is split
        emit(v[k], e[k], v[(k + 2) % 3], p);
        emit(e[k], v[(k + 1) % 3], v[(k + 2) % 3], p);
      } else {
        const int k = !has[0] ? 0 : !has[1] ? 1 : 2;  // edge v[k] -> v[k+1] is whole
        const std::uint32_t a = v[k], b = v[(k + 1) % 3], c = v[(k + 2) % 3];
        const std::uint32_t mbc = e[(k + 1) % 3], mca = e[(k + 2) % 3];
        emit(a, b, mbc, p);
        emit(a, mbc, mca, p);
        emit(mca, mbc, c, p);
      }
      if (n > 0)
        for (int k = 0; k < 3; ++k) patch[v[k]] = 1;
    }
    m.indices.swap(idx);
    m.tri_parts.swap(parts);
  }

  // Displace: inward along the normal by the depth at the rest position.
  std::vector<std::uint32_t> moved;
  for (std::uint32_t v = 0; v < m.P.size(); ++v) {
    if (!patch[v] && !lines.near(rest(v))) continue;
    const float d = lines.depth(rest(v));
    if (d <= 0.f) continue;
    if (!patch[v]) patch[v] = 1;
    moved.push_back(v);
    st.max_depth_mm = std::max(st.max_depth_mm, d);
  }
  for (size_t k = 0; k < moved.size(); ++k) {
    const std::uint32_t v = moved[k];
    const glm::vec3 n = m.N.empty() ? glm::vec3(0.f) : m.N[v];
    m.P[v] -= lines.depth(rest(v)) * n;
  }
  st.displaced_vertices = moved.size();
  // Normals of the patch: tilt by (displaced facet normal - undisplaced facet normal).
  if (!m.N.empty() && !moved.empty()) {
    std::vector<glm::vec3> fd(m.P.size(), glm::vec3(0.f)), fu(m.P.size(), glm::vec3(0.f));
    std::vector<char> is_moved(m.P.size(), 0);
    for (size_t k = 0; k < moved.size(); ++k) is_moved[moved[k]] = 1;
    auto p_undisp = [&](std::uint32_t v) {
      if (!is_moved[v]) return m.P[v];
      return m.P[v] + lines.depth(rest(v)) * m.N[v];
    };
    for (size_t t = 0; t < m.triangle_count(); ++t) {
      const std::uint32_t a = m.indices[t * 3], b = m.indices[t * 3 + 1], c = m.indices[t * 3 + 2];
      if (!patch[a] && !patch[b] && !patch[c]) continue;
      const glm::vec3 nd = glm::cross(m.P[b] - m.P[a], m.P[c] - m.P[a]);
      const glm::vec3 nu = glm::cross(p_undisp(b) - p_undisp(a), p_undisp(c) - p_undisp(a));
      for (auto v : {a, b, c}) {
        fd[v] += nd;
        fu[v] += nu;
      }
    }
    for (std::uint32_t v = 0; v < m.P.size(); ++v) {
      if (!patch[v] || glm::length(fd[v]) == 0.f || glm::length(fu[v]) == 0.f) continue;
      const glm::vec3 n = m.N[v] + glm::normalize(fd[v]) - glm::normalize(fu[v]);
      if (glm::length(n) > 1e-6f) m.N[v] = glm::normalize(n);
    }
  }
  st.triangles_after = m.triangle_count();
  st.vertices_after = m.P.size();
  const size_t per_vertex = sizeof(glm::vec3) * (1 + !m.N.empty() + !m.Pref.empty()) + (m.uv.empty() ? 0 : sizeof(glm::vec2)) +
                            (m.wrinkle.empty() ? 0 : sizeof(float)) + (m.crease.empty() ? 0 : sizeof(float));
  st.bytes_added = (st.vertices_after - v_before) * per_vertex + (st.triangles_after - t_before) * (3 * sizeof(std::uint32_t) + sizeof(surface::Part));
  st.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return st;
}

}  // namespace mien::render
