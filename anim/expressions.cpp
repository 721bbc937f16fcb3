#include "anim/expressions.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>
#include <sstream>

#include <glm/geometric.hpp>

#include "anim/muscles.h"
#include "core/error.h"
#include "core/files.h"
#include "core/lines.h"

namespace mien::anim {

namespace {

using surface::HeadModel;

const char* kSides[2] = {"l", "r"};
float side_sign(int s) { return s == 0 ? 1.f : -1.f; }  // +x is the head's left

glm::vec3 at(const HeadModel& h, const std::vector<glm::vec3>& skin, const std::string& lm) {
  return skin[h.skin.landmark(lm)];
}

// Highest point of the iris of one eye (posed parts), or the eye centre + radius * sin(27°) when
// the head has no iris faces.
float iris_top(const HeadModel& h, const std::vector<std::vector<glm::vec3>>& parts, int side) {
  const surface::Attachment att = side == 0 ? surface::Attachment::EyeLeft : surface::Attachment::EyeRight;
  float top = -1e30f;
  for (size_t i = 0; i < h.parts.size() && i < parts.size(); ++i) {
    const auto& m = h.parts[i].mesh;
    if (h.parts[i].attachment != att) continue;
    size_t k = 0;
    for (int f = 0; f < m.face_count(); ++f) {
      const int n = m.face_vertex_counts[f];
      if (m.face_parts[f] == surface::Part::Iris)
        for (int j = 0; j < n; ++j) top = std::max(top, parts[i][m.face_vertex_indices[k + j]].y);
      k += n;
    }
  }
  if (top > -1e29f) return top;
  const glm::vec3 c = side == 0 ? h.eye_center_l : h.eye_center_r;
  return c.y + h.eye_radius * 0.454f;
}

// The height of the lower incisors' edge: the most forward vertex (at rest) of the lower teeth,
// posed; 0 when the head has no lower teeth.
float lower_incisor_y(const HeadModel& h, const std::vector<std::vector<glm::vec3>>& parts) {
  for (size_t i = 0; i < h.parts.size() && i < parts.size(); ++i) {
    const auto& m = h.parts[i].mesh;
    if (m.name != "teeth_lower" || m.points.empty()) continue;
    size_t front = 0;
    for (size_t v = 1; v < m.points.size(); ++v)
      if (m.points[v].z > m.points[front].z + 1e-4f ||
          (std::fabs(m.points[v].z - m.points[front].z) <= 1e-4f && m.points[v].y > m.points[front].y))
        front = v;
    return parts[i][front].y;
  }
  return 0.f;
}

// The mean y of the ring4 vertices below the lower lid, under the fissure: the cheek just under the eye.
float cheek_y(const HeadModel& h, const std::vector<glm::vec3>& skin, int side) {
  const std::string e = std::string("eye_") + kSides[side];
  const auto* ring = h.skin.find_loop(e + ".ring4");
  if (!ring) ring = h.skin.find_loop(e + ".ring3");
  if (!ring) return at(h, skin, e + ".lower_lid").y;
  // The infraorbital cheek under the palpebral fissure: the ring's vertices below the lid and
  // within 10 mm of the lid's middle across (not its sides at the canthi, which AU6 barely moves).
  const glm::vec3 lid = h.skin.points[h.skin.landmark(e + ".lower_lid")];
  double sum = 0;
  int n = 0;
  for (int v : ring->vertices)
    if (h.skin.points[v].y < lid.y && std::fabs(h.skin.points[v].x - lid.x) < 10.f) { sum += skin[v].y; ++n; }
  return n ? static_cast<float>(sum / n) : at(h, skin, e + ".lower_lid").y;
}

// Absolute values of one skin state; measure_face() takes posed minus rest for displacements.
Measures raw(const HeadModel& h, const std::vector<glm::vec3>& skin, const std::vector<std::vector<glm::vec3>>& parts) {
  Measures m;
  auto both = [&](auto fn) { return 0.5 * (fn(0) + fn(1)); };
  auto lm = [&](const std::string& base, int s) { return at(h, skin, base + "_" + kSides[s]); };
  auto lm_dot = [&](const std::string& base, const std::string& tail, int s) {
    return at(h, skin, base + "_" + kSides[s] + "." + tail);
  };
  m["brow_inner_up"] = both([&](int s) { return lm_dot("brow", "inner", s).y; });
  m["brow_mid_up"] = both([&](int s) { return lm_dot("brow", "mid", s).y; });
  m["brow_outer_up"] = both([&](int s) { return lm_dot("brow", "outer", s).y; });
  m["brow_in"] = both([&](int s) { return -side_sign(s) * lm_dot("brow", "inner", s).x; });
  m["upper_lid_up"] = both([&](int s) { return lm_dot("eye", "upper_lid", s).y; });
  m["lower_lid_up"] = both([&](int s) { return lm_dot("eye", "lower_lid", s).y; });
  m["eye_aperture"] = both([&](int s) { return glm::length(lm_dot("eye", "upper_lid", s) - lm_dot("eye", "lower_lid", s)); });
  m["sclera_above_iris"] = both([&](int s) { return lm_dot("eye", "upper_lid", s).y - iris_top(h, parts, s); });
  m["cheek_up"] = both([&](int s) { return cheek_y(h, skin, s); });
  m["ala_up"] = both([&](int s) { return at(h, skin, std::string("nose.wing_") + kSides[s]).y; });
  m["upper_lip_up"] = at(h, skin, "lip.upper_mid").y;
  m["lower_lip_down"] = -at(h, skin, "lip.lower_mid").y;
  m["corner_up"] = both([&](int s) { return lm("mouth.corner", s).y; });
  m["corner_out"] = both([&](int s) { return side_sign(s) * lm("mouth.corner", s).x; });
  m["corner_back"] = both([&](int s) { return -lm("mouth.corner", s).z; });
  m["mouth_width"] = glm::length(at(h, skin, "mouth.corner_l") - at(h, skin, "mouth.corner_r"));
  m["mouth_opening"] = at(h, skin, "lip.upper_mid").y - at(h, skin, "lip.lower_mid").y;
  m["jaw_drop"] = -lower_incisor_y(h, parts);
  m["chin_up"] = at(h, skin, "chin").y;
  m["lips_forward"] = 0.5 * (at(h, skin, "lip.upper_mid").z + at(h, skin, "lip.lower_mid").z);
  return m;
}

// Newell normal of face f.
glm::vec3 face_normal(const surface::ControlMesh& m, const std::vector<glm::vec3>& p, int first, int n) {
  glm::vec3 nrm(0.f);
  for (int j = 0; j < n; ++j) {
    const glm::vec3& a = p[m.face_vertex_indices[first + j]];
    const glm::vec3& b = p[m.face_vertex_indices[first + (j + 1) % n]];
    nrm += glm::vec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
  }
  return nrm;
}


glm::vec3 closest_on_triangle(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
  const glm::vec3 ab = b - a, ac = c - a, ap = p - a;
  const float d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0.f && d2 <= 0.f) return a;
  const glm::vec3 bp = p - b;
  const float d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0.f && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0.f && d1 >= 0.f && d3 <= 0.f) return a + ab * (d1 / (d1 - d3));
  const glm::vec3 cp = p - c;
  const float d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0.f && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0.f && d2 >= 0.f && d6 <= 0.f) return a + ac * (d2 / (d2 - d6));
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0.f && (d4 - d3) >= 0.f && (d5 - d6) >= 0.f) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const float den = 1.f / (va + vb + vc);
  return a + ab * (vb * den) + ac * (vc * den);
}

// Signed distance from p to the surface of mesh m at points `pts` (faces fanned into triangles;
// outside = the side the counter-clockwise faces face). *unsigned_out gets |distance|.
float signed_distance_to(const surface::ControlMesh& m, const std::vector<glm::vec3>& pts, const glm::vec3& p,
                         float* unsigned_out) {
  float best = 1e30f, sign = 1.f, decisive = -1.f;
  size_t k = 0;
  for (int f = 0; f < m.face_count(); ++f) {
    const int n = m.face_vertex_counts[f];
    for (int j = 1; j + 1 < n; ++j) {
      const glm::vec3 &a = pts[m.face_vertex_indices[k]], &b = pts[m.face_vertex_indices[k + j]],
                      &c = pts[m.face_vertex_indices[k + j + 1]];
      const glm::vec3 nrm = glm::cross(b - a, c - a);
      const float ln = glm::length(nrm);
      if (ln < 1e-12f) continue;
      const glm::vec3 q = closest_on_triangle(p, a, b, c);
      const float d = glm::length(p - q);
      const float dec = d > 1e-6f ? std::fabs(glm::dot(p - q, nrm)) / (d * ln) : 1.f;
      if (d < best - 1e-4f || (d <= best + 1e-4f && dec > decisive)) {
        best = std::min(best, d);
        decisive = dec;
        sign = glm::dot(p - q, nrm) >= 0.f ? 1.f : -1.f;
      }
    }
    k += n;
  }
  *unsigned_out = best;
  return sign * best;
}

double min_pair_gap(const HeadModel& h, const std::vector<glm::vec3>& skin, const std::string& ring_name,
                    const std::string& a, const std::string& b, const std::string& judge) {
  const auto* ring = h.skin.find_loop(ring_name);
  if (!ring) return 0.0;
  const int ka = ring_position(ring->vertices, h.skin.landmark(a)), kb = ring_position(ring->vertices, h.skin.landmark(b));
  if (ka < 0 || kb < 0) return 0.0;
  const auto* j = h.skin.find_loop(judge);
  double worst = 1e30;
  for (auto [u, l] : ring_upper_lower_pairs(ring->vertices, ka, kb, h.skin.points, j ? j->vertices : std::vector<int>{}))
    worst = std::min(worst, double(skin[ring->vertices[u]].y - skin[ring->vertices[l]].y));
  return worst > 1e29 ? 0.0 : worst;
}

}  // namespace

const std::vector<MeasureInfo>& measure_infos() {
  static const std::vector<MeasureInfo> k{
      {"brow_inner_up", "mm", "inner brow heads up (brow_{l,r}.inner, mean of both sides)"},
      {"brow_mid_up", "mm", "brow middles up (brow_{l,r}.mid)"},
      {"brow_outer_up", "mm", "brow tails up (brow_{l,r}.outer)"},
      {"brow_in", "mm", "inner brow heads towards the midline (each side)"},
      {"upper_lid_up", "mm", "upper lid margin up (eye_{l,r}.upper_lid)"},
      {"lower_lid_up", "mm", "lower lid margin up (eye_{l,r}.lower_lid)"},
      {"eye_aperture_pct", "%", "change of the lid margins' distance at mid-pupil"},
      {"sclera_above_iris", "mm", "upper lid margin above the top of the iris (posed; < 0 covers it)"},
      {"cheek_up", "mm", "infraorbital cheek up (eye ring 4 below the lower lid, under the fissure)"},
      {"ala_up", "mm", "nasal alae up (nose.wing_{l,r})"},
      {"upper_lip_up", "mm", "upper lip midline up (lip.upper_mid)"},
      {"lower_lip_down", "mm", "lower lip midline down (lip.lower_mid)"},
      {"corner_up", "mm", "lip corners up (mouth.corner_{l,r})"},
      {"corner_out", "mm", "lip corners outwards, away from the midline"},
      {"corner_back", "mm", "lip corners backwards (into the face)"},
      {"corner_excursion", "mm", "length of the lip corners' 3D displacement"},
      {"mouth_width_pct", "%", "change of the corner-to-corner mouth width"},
      {"mouth_opening", "mm", "lip midline gap, upper minus lower lip (posed)"},
      {"jaw_drop", "mm", "lower incisors down (the jaw's drop at the front teeth)"},
      {"chin_up", "mm", "chin up (mentalis boss)"},
      {"lips_forward", "mm", "lip midlines forward (mean of upper and lower)"},
  };
  return k;
}

Measures measure_face(const HeadModel& head, const std::vector<glm::vec3>& skin,
                      const std::vector<std::vector<glm::vec3>>& parts) {
  std::vector<std::vector<glm::vec3>> rest_parts;
  for (const auto& p : head.parts) rest_parts.push_back(p.mesh.points);
  const Measures r = raw(head, head.skin.points, rest_parts), p = raw(head, skin, parts);
  Measures out;
  for (const auto& [k, v] : p) out[k] = v - r.at(k);
  out["eye_aperture_pct"] = 100.0 * (p.at("eye_aperture") / r.at("eye_aperture") - 1.0);
  out.erase("eye_aperture");
  out["mouth_width_pct"] = 100.0 * (p.at("mouth_width") / r.at("mouth_width") - 1.0);
  out.erase("mouth_width");
  out["sclera_above_iris"] = p.at("sclera_above_iris");
  out["mouth_opening"] = p.at("mouth_opening");
  double exc = 0;
  for (int s = 0; s < 2; ++s) {
    const int v = head.skin.landmark(std::string("mouth.corner_") + kSides[s]);
    exc += 0.5 * glm::length(skin[v] - head.skin.points[v]);
  }
  out["corner_excursion"] = exc;
  return out;
}

std::string AuTarget::label() const {
  std::string s = "AU";
  for (size_t i = 0; i < aus.size(); ++i) s += (i ? "+" : "") + std::to_string(aus[i]);
  return s;
}

FacePose AuTarget::pose(float intensity) const {
  FacePose p;
  for (int au : aus) p.au[au] = intensity;
  return p;
}

std::vector<AuTarget> parse_au_targets(const std::string& text, const std::string& file) {
  std::set<std::string> known;
  for (const auto& m : measure_infos()) known.insert(m.name);
  std::vector<AuTarget> out;
  LineReader in(text, file);
  for (Line l; in.next(l);) {
    AuTarget t;
    t.line = l.number();
    const Token& aus = l.next("AUS");
    for (size_t start = 0; start <= aus.text.size();) {
      const size_t plus = std::min(aus.text.find('+', start), aus.text.size());
      const Token au{aus.text.substr(start, plus - start), aus.column + static_cast<int>(start)};
      long long v = 0;
      const auto [p, ec] = std::from_chars(au.text.data(), au.text.data() + au.text.size(), v);
      if (au.text.empty() || ec != std::errc() || p != au.text.data() + au.text.size())
        l.fail(au, "'" + aus.text + "' is not AUs like 1 or 1+2");
      if (v < 1 || v >= kMaxAu) l.fail(au, "AU" + au.text + " is out of range");
      t.aus.push_back(static_cast<int>(v));
      start = plus + 1;
    }
    const Token& measure = l.next("MEASURE");
    if (!known.count(measure.text)) l.fail(measure, "unknown measure '" + measure.text + "'");
    t.measure = measure.text;
    t.lo = l.number("LO", -1e9, 1e9);
    const size_t hi = l.position();  // (its token, once read)
    t.hi = l.number("HI", -1e9, 1e9);
    if (t.lo > t.hi) l.fail(l[hi], "the range's low end is above its high end");
    t.source = l.rest("SOURCE (every row needs a source)");
    out.push_back(std::move(t));
  }
  if (out.empty()) throw InputError(file, 0, "no targets");
  return out;
}

std::vector<AuTarget> load_au_targets(const std::filesystem::path& path) {
  return parse_au_targets(read_text_file(path), path.string());
}

std::vector<AuTarget> default_au_targets() { return load_au_targets(data_file("tables/au_targets.tsv")); }

std::vector<int> target_aus(const std::vector<AuTarget>& targets) {
  std::set<int> s;
  for (const auto& t : targets)
    if (t.aus.size() == 1) s.insert(t.aus[0]);
  return {s.begin(), s.end()};
}

Plausibility plausibility(const HeadModel& head, const std::vector<glm::vec3>& skin,
                          const std::vector<std::vector<glm::vec3>>& parts) {
  Plausibility out;
  const auto& m = head.skin;
  // Lip vertices: every vertex of a Lips face.
  std::set<int> lips;
  {
    size_t k = 0;
    for (int f = 0; f < m.face_count(); ++f) {
      const int n = m.face_vertex_counts[f];
      if (m.face_parts[f] == surface::Part::Lips)
        for (int j = 0; j < n; ++j) lips.insert(m.face_vertex_indices[k + j]);
      k += n;
    }
  }
  // Signed distance to the teeth: to the closest point of their triangulated cage, signed by the
  // normal of the triangle that point lies on (the most decisive one at shared edges). A lip vertex
  // within 4 mm of them is judged when it is outside them at rest (the inner lip's tucked rings
  // may sit in the dentition's cage at rest).
  out.lip_teeth = 1e30;
  for (size_t i = 0; i < head.parts.size() && i < parts.size(); ++i) {
    const auto& tm = head.parts[i].mesh;
    if (tm.name.rfind("teeth", 0) != 0) continue;
    float rest_near = 0.f, posed_near = 0.f;
    for (int v : lips) {
      const float dp = signed_distance_to(tm, parts[i], skin[v], &posed_near);
      if (posed_near > 4.f) continue;
      const float dr = signed_distance_to(tm, tm.points, m.points[v], &rest_near);
      if (rest_near <= 4.f && dr < 0.f) continue;
      out.lip_teeth = std::min(out.lip_teeth, double(dp));
    }
  }
  if (out.lip_teeth > 1e29) out.lip_teeth = 4.0;
  // Lids against the eyeballs (the cornea's apex radius, as the rig's contact uses).
  out.lid_eyeball = 1e30;
  for (int s = 0; s < 2; ++s) {
    const surface::Attachment att = s == 0 ? surface::Attachment::EyeLeft : surface::Attachment::EyeRight;
    const glm::vec3 c = s == 0 ? head.eye_center_l : head.eye_center_r;
    float radius = head.eye_radius;
    for (const auto& part : head.parts)
      if (part.attachment == att)
        for (const auto& p : part.mesh.points) radius = std::max(radius, glm::length(p - c));
    const std::string e = std::string("eye_") + kSides[s];
    for (const char* ring : {".ring0", ".ring1", ".tuck"})
      if (const auto* l = m.find_loop(e + ring))
        for (int v : l->vertices) out.lid_eyeball = std::min(out.lid_eyeball, double(glm::length(skin[v] - c) - radius));
  }
  if (out.lid_eyeball > 1e29) out.lid_eyeball = 0.0;
  // Faces turned over: the normal turned by more than 120° from rest. The tucked rings inside the
  // lids and lips (hidden, they fold by design when the margins meet) are not judged.
  std::vector<bool> tucked(m.points.size(), false);
  for (const auto& l : m.loops)
    if (l.name.find(".tuck") != std::string::npos)
      for (int v : l.vertices) tucked[v] = true;
  {
    size_t k = 0;
    for (int f = 0; f < m.face_count(); ++f) {
      const int n = m.face_vertex_counts[f];
      const glm::vec3 a = face_normal(m, m.points, static_cast<int>(k), n), b = face_normal(m, skin, static_cast<int>(k), n);
      const float la = glm::length(a), lb = glm::length(b);
      bool judged = 0.5f * la >= 2.f;  // the small faces (< 2 mm²) at the commissures and canthi crease
      for (int j = 0; j < n && judged; ++j) judged = !tucked[m.face_vertex_indices[k + j]];
      if (judged && (lb < 1e-9f || glm::dot(a, b) < -0.5f * la * lb)) ++out.flipped_faces;
      k += n;
    }
  }
  out.lid_order = std::min(min_pair_gap(head, skin, "eye_l.ring0", "eye_l.inner", "eye_l.outer", "eye_l.ring2"),
                           min_pair_gap(head, skin, "eye_r.ring0", "eye_r.inner", "eye_r.outer", "eye_r.ring2"));
  out.lip_order = min_pair_gap(head, skin, "mouth.ring0", "mouth.corner_r", "mouth.corner_l", "mouth.ring2");
  return out;
}

const std::vector<std::string>& emotion_names() {
  static const std::vector<std::string> k{"happiness", "sadness", "surprise", "fear", "anger", "disgust"};
  return k;
}

FacePose emotion_pose(const RuleSet& rules, const std::string& emotion, double intensity) {
  for (const Rule* r : rules.channel_rules(Channel::Emotion)) {
    if (r->trigger != TriggerKind::Emotion || !r->conditions.empty() || !r->has_label(emotion)) continue;
    FacePose p;
    for (const auto& a : r->aus) p.au[a.au] = static_cast<float>(std::clamp(a.at(intensity), 0.0, 1.0));
    return p;
  }
  throw InputError("the rules have no emotion rule for '" + emotion + "'");
}

}  // namespace mien::anim
