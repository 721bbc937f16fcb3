#include "scenes/head_ageing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <glm/geometric.hpp>

#include "core/mirror.h"
#include "core/error.h"
#include "core/files.h"
#include "core/lines.h"

namespace mien::scenes {


bool AgeingEffect::mirrored() const { return !right_twin(landmark).empty(); }

float AgeingEffect::amount(float age) const { return std::min(max, rate * std::max(0.f, age - onset)); }

const AgeingEffect* SoftTissueAgeing::find(const std::string& name) const {
  for (const auto& e : effects)
    if (e.name == name) return &e;
  return nullptr;
}

SoftTissueAgeing SoftTissueAgeing::parse(std::string_view text, const std::string& file) {
  SoftTissueAgeing t;
  LineReader in(std::string(text), file);
  for (Line l; in.next(l);) {
    // The columns; the source is the rest of the line after `source`.
    std::vector<Token> f;
    std::string source;
    while (!l.done()) {
      f.push_back(l.next("a field"));
      if (f.back().text == "source") {
        if (!l.done()) source = l.rest("the source");
        break;
      }
    }
    // NAME LANDMARK ox oy oz rx ry rz ONLY MODE dx dy dz onset rate max source TEXT
    constexpr size_t kFields = 17;
    if (f.size() != kFields || f.back().text != "source")
      l.fail(f.front(), "expected NAME LANDMARK ox oy oz rx ry rz any|lips|notlips|ears move|normal|squeeze dx dy dz ONSET RATE MAX source TEXT");
    if (source.empty()) l.fail(f.back(), "effect '" + f[0].text + "' has no source");
    AgeingEffect e;
    e.name = f[0].text;
    if (t.find(e.name)) l.fail(f[0], "effect '" + e.name + "' is defined twice");
    e.landmark = f[1].text;
    constexpr float kAny = std::numeric_limits<float>::max();
    auto num = [&](size_t k, const char* what) { return real_in(l, f[k], what, -kAny, kAny); };
    e.offset = {num(2, "ox"), num(3, "oy"), num(4, "oz")};
    e.radius = {num(5, "rx"), num(6, "ry"), num(7, "rz")};
    for (int k = 0; k < 3; ++k)
      if (!(e.radius[k] > 0.f)) l.fail(f[5 + k], "radius must be positive");
    const std::string& only = f[8].text;
    if (only == "any") e.only = AgeingEffect::Only::Any;
    else if (only == "lips") e.only = AgeingEffect::Only::Lips;
    else if (only == "notlips") e.only = AgeingEffect::Only::NotLips;
    else if (only == "ears") e.only = AgeingEffect::Only::Ears;
    else l.fail(f[8], "unknown vertex set '" + only + "' (any, lips, notlips, ears)");
    const std::string& mode = f[9].text;
    if (mode == "move") e.mode = AgeingEffect::Mode::Move;
    else if (mode == "normal") e.mode = AgeingEffect::Mode::Normal;
    else if (mode == "squeeze") e.mode = AgeingEffect::Mode::Squeeze;
    else l.fail(f[9], "unknown mode '" + mode + "' (move, normal, squeeze)");
    e.dir = {num(10, "dx"), num(11, "dy"), num(12, "dz")};
    if (e.mode == AgeingEffect::Mode::Move) {
      if (glm::length(e.dir) < 1e-6f) l.fail(f[10], "move direction is zero");
      e.dir = glm::normalize(e.dir);
    } else if (e.mode == AgeingEffect::Mode::Normal && std::fabs(e.dir.x) != 1.f) {
      l.fail(f[10], "normal: dx must be +1 (out) or -1 (in)");
    }
    e.onset = num(13, "onset");
    e.rate = num(14, "rate");
    e.max = num(15, "max");
    if (e.onset < 0.f || e.onset > 130.f) l.fail(f[13], "onset age must be 0..130");
    if (e.rate < 0.f) l.fail(f[14], "rate must not be negative");
    if (e.max < 0.f || (e.mode == AgeingEffect::Mode::Squeeze && e.max > 0.9f))
      l.fail(f[15], "max must be >= 0 (a squeeze at most 0.9)");
    e.source = source;
    t.effects.push_back(std::move(e));
  }
  if (t.effects.empty()) throw InputError(file, 0, "no ageing effects");
  return t;
}

SoftTissueAgeing SoftTissueAgeing::load(const std::filesystem::path& path) {
  return parse(read_text_file(path), path.string());
}

SoftTissueAgeing SoftTissueAgeing::load_default() { return load(data_file("head/ageing.tsv")); }

std::vector<glm::vec3> ageing_displacements(const surface::HeadModel& head, const SoftTissueAgeing& table, float age) {
  return ageing_displacements(head, head.skin, table, age);
}

std::vector<glm::vec3> ageing_displacements(const surface::HeadModel& head, const surface::ControlMesh& m,
                                            const SoftTissueAgeing& table, float age) {
  const int n = m.vertex_count();
  const bool ears = &m != &head.skin;  // a soft-tissue part: only the "ears" effects move it
  std::vector<glm::vec3> out(static_cast<size_t>(n), glm::vec3(0.f));
  // Rest vertex normals (area weighted) and the vertices on lip faces.
  std::vector<glm::vec3> normal(static_cast<size_t>(n), glm::vec3(0.f));
  std::vector<char> on_lips(static_cast<size_t>(n), 0);
  for (int f = 0, o = 0; f < m.face_count(); o += m.face_vertex_counts[f], ++f) {
    const int c = m.face_vertex_counts[f];
    glm::vec3 nf(0.f);
    for (int k = 0; k < c; ++k) {
      const glm::vec3& a = m.points[m.face_vertex_indices[o + k]];
      const glm::vec3& b = m.points[m.face_vertex_indices[o + (k + 1) % c]];
      nf += glm::cross(a, b);
    }
    const bool lips = f < static_cast<int>(m.face_parts.size()) && m.face_parts[f] == surface::Part::Lips;
    for (int k = 0; k < c; ++k) {
      const int v = m.face_vertex_indices[o + k];
      normal[v] += nf;
      if (lips) on_lips[v] = 1;
    }
  }
  for (auto& v : normal) v = glm::length(v) > 0.f ? glm::normalize(v) : glm::vec3(0.f, 0.f, 1.f);

  for (const AgeingEffect& e : table.effects) {
    const float amount = e.amount(age);
    if (amount <= 0.f) continue;
    std::vector<std::pair<std::string, float>> sides{{e.landmark, 1.f}};
    if (e.mirrored()) sides.emplace_back(right_twin(e.landmark), -1.f);
    for (const auto& [lm, sx] : sides) {
      const glm::vec3 mirror{sx, 1.f, 1.f};
      const glm::vec3 c = head.skin.points[head.skin.landmark(lm)] + e.offset * mirror;
      for (int v = 0; v < n; ++v) {
        if (e.only == AgeingEffect::Only::Lips && !on_lips[v]) continue;
        if (e.only == AgeingEffect::Only::NotLips && on_lips[v]) continue;
        if ((e.only == AgeingEffect::Only::Ears) != ears) continue;
        const glm::vec3 p = m.points[v];
        // A mirrored effect acts on its own side only, so the two sides never add up twice.
        if (e.mirrored() && p.x * sx < 0.f) continue;
        const glm::vec3 q = (p - c) / e.radius;
        const float d2 = glm::dot(q, q);
        if (d2 > 9.f) continue;  // w < 1.2e-4
        // A midline vertex is reached from both sides: half from each.
        const float w = std::exp(-d2) * (e.mirrored() && std::fabs(p.x) < 1e-3f ? 0.5f : 1.f);
        switch (e.mode) {
          case AgeingEffect::Mode::Move: out[v] += w * amount * e.dir * mirror; break;
          case AgeingEffect::Mode::Normal: out[v] += w * amount * e.dir.x * normal[v]; break;
          case AgeingEffect::Mode::Squeeze: out[v] -= w * amount * (p - c) * e.dir; break;
        }
      }
    }
  }
  return out;
}

void age_soft_tissue(surface::HeadModel& head, const SoftTissueAgeing& table) {
  // The soft-tissue parts first: their regions are placed on the skin's rest landmarks.
  for (auto& part : head.parts) {
    if (!part.soft_tissue) continue;
    const auto d = ageing_displacements(head, part.mesh, table, head.params.age);
    for (size_t v = 0; v < d.size(); ++v) part.mesh.points[v] += d[v];
  }
  const auto d = ageing_displacements(head, table, head.params.age);
  for (size_t v = 0; v < d.size(); ++v) head.skin.points[v] += d[v];
}

}  // namespace mien::scenes
