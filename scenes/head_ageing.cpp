#include "scenes/head_ageing.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <glm/geometric.hpp>

#include "core/fields.h"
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
    const int line = l.number();
    // Fields with their columns; the source is the rest of the line after `source`.
    std::vector<std::pair<std::string, int>> f;
    std::string source;
    while (!l.done()) {
      const Token& t = l.next("a field");
      f.emplace_back(t.text, t.column);
      if (t.text == "source") {
        if (!l.done()) source = l.rest("the source");
        break;
      }
    }
    // NAME LANDMARK ox oy oz rx ry rz ONLY MODE dx dy dz onset rate max source TEXT
    constexpr size_t kFields = 17;
    if (f.size() != kFields || f.back().first != "source")
      throw InputError(file, line, "expected NAME LANDMARK ox oy oz rx ry rz any|lips|notlips|ears move|normal|squeeze dx dy dz ONSET RATE MAX source TEXT", f.front().second);
    if (source.empty()) throw InputError(file, line, "effect '" + f[0].first + "' has no source", f.back().second);
    AgeingEffect e;
    e.name = f[0].first;
    if (t.find(e.name)) throw InputError(file, line, "effect '" + e.name + "' is defined twice", f[0].second);
    e.landmark = f[1].first;
    auto num = [&](size_t k) { return parse_float_field(f[k].first, file, line, f[k].second); };
    e.offset = {num(2), num(3), num(4)};
    e.radius = {num(5), num(6), num(7)};
    for (int k = 0; k < 3; ++k)
      if (!(e.radius[k] > 0.f)) throw InputError(file, line, "radius must be positive", f[5 + k].second);
    const std::string& only = f[8].first;
    if (only == "any") e.only = AgeingEffect::Only::Any;
    else if (only == "lips") e.only = AgeingEffect::Only::Lips;
    else if (only == "notlips") e.only = AgeingEffect::Only::NotLips;
    else if (only == "ears") e.only = AgeingEffect::Only::Ears;
    else throw InputError(file, line, "unknown vertex set '" + only + "' (any, lips, notlips, ears)", f[8].second);
    const std::string& mode = f[9].first;
    if (mode == "move") e.mode = AgeingEffect::Mode::Move;
    else if (mode == "normal") e.mode = AgeingEffect::Mode::Normal;
    else if (mode == "squeeze") e.mode = AgeingEffect::Mode::Squeeze;
    else throw InputError(file, line, "unknown mode '" + mode + "' (move, normal, squeeze)", f[9].second);
    e.dir = {num(10), num(11), num(12)};
    if (e.mode == AgeingEffect::Mode::Move) {
      if (glm::length(e.dir) < 1e-6f) throw InputError(file, line, "move direction is zero", f[10].second);
      e.dir = glm::normalize(e.dir);
    } else if (e.mode == AgeingEffect::Mode::Normal && std::fabs(e.dir.x) != 1.f) {
      throw InputError(file, line, "normal: dx must be +1 (out) or -1 (in)", f[10].second);
    }
    e.onset = num(13);
    e.rate = num(14);
    e.max = num(15);
    if (e.onset < 0.f || e.onset > 130.f) throw InputError(file, line, "onset age must be 0..130", f[13].second);
    if (e.rate < 0.f) throw InputError(file, line, "rate must not be negative", f[14].second);
    if (e.max < 0.f || (e.mode == AgeingEffect::Mode::Squeeze && e.max > 0.9f))
      throw InputError(file, line, "max must be >= 0 (a squeeze at most 0.9)", f[15].second);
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
