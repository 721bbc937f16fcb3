#include "anim/muscles.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include <glm/geometric.hpp>

#include "core/error.h"
#include "core/files.h"
#include "core/lines.h"
#include "core/math.h"

namespace mien::anim {

namespace {

glm::vec3 rotate(const glm::vec3& v, const glm::vec3& a, float t) {
  const float c = std::cos(t), s = std::sin(t);
  return v * c + glm::cross(a, v) * s + a * glm::dot(a, v) * (1.f - c);
}

// A number inside token `t` (the whole token, or the part of it at `offset`), for errors at
// its column.
float parse_float(const Line& l, const Token& t, const std::string& s, const std::string& what, int offset = 0) {
  constexpr float kAny = std::numeric_limits<float>::max();
  return real_in(l, Token{s, t.column + offset}, what, -kAny, kAny);  // core/lines.h's one number reader
}
float parse_float(const Line& l, const Token& t, const std::string& what) { return parse_float(l, t, t.text, what); }

// "(x,y,z)" as written in `s`, which stands at byte `offset` of token `t`.
glm::vec3 parse_vec(const Line& l, const Token& t, const std::string& s, const std::string& what, int offset = 0) {
  if (s.size() < 2 || s.front() != '(' || s.back() != ')')
    l.fail(what + ": expected (x,y,z), got '" + s + "'", t.column + offset);
  std::vector<float> v;
  size_t start = 1;
  while (start <= s.size() - 1) {
    size_t comma = s.find(',', start);
    if (comma == std::string::npos || comma > s.size() - 1) comma = s.size() - 1;
    v.push_back(parse_float(l, t, s.substr(start, comma - start), what, offset + static_cast<int>(start)));
    start = comma + 1;
  }
  if (v.size() != 3) l.fail(what + ": expected three numbers in '" + s + "'", t.column + offset);
  return {v[0], v[1], v[2]};
}

std::string substitute(std::string s, const std::string& side) {
  for (size_t p; (p = s.find("{s}")) != std::string::npos;) s.replace(p, 3, side);
  return s;
}

// A muscle definition line for one side.
struct Def {
  const Line* line = nullptr;
  std::map<std::string, Token> kv;  // key -> its value, with the value's column
  std::string side;  // "l", "r" or "" (midline)
  bool mirror = false;
  const surface::HeadModel* head = nullptr;

  bool has(const std::string& k) const { return kv.count(k) > 0; }
  const Token& value(const std::string& k) const {
    auto it = kv.find(k);
    if (it == kv.end()) line->fail("missing " + k + "=", line->end_column());
    return it->second;
  }
  const std::string& raw(const std::string& k) const { return value(k).text; }
  // An error at key k's value (at the line's first column when k is not given).
  [[noreturn]] void fail(const std::string& k, const std::string& what) const {
    auto it = kv.find(k);
    line->fail(what, it == kv.end() ? 0 : it->second.column);
  }
  std::string text(const std::string& k) const { return substitute(raw(k), side); }
  float num(const std::string& k) const { return parse_float(*line, value(k), k); }
  float num(const std::string& k, float dflt) const { return has(k) ? num(k) : dflt; }
  float positive(const std::string& k) const {
    const float v = num(k);
    if (!(v > 0.f)) fail(k, k + " must be positive");
    return v;
  }
  glm::vec3 dir(const std::string& k) const {
    glm::vec3 v = parse_vec(*line, value(k), raw(k), k);
    if (glm::length(v) < 1e-6f) fail(k, k + " must not be zero");
    if (mirror) v = {v.x, -v.y, -v.z};  // an axis (axial vector) mirrored across x = 0
    return glm::normalize(v);
  }
  glm::vec3 radii(const std::string& k) const {
    const glm::vec3 v = parse_vec(*line, value(k), raw(k), k);
    if (!(v.x > 0 && v.y > 0 && v.z > 0)) fail(k, k + " must be positive");
    return v;
  }
  glm::vec3 point(const std::string& k) const {
    std::string s = text(k);
    glm::vec3 off(0.f);
    if (auto p = s.find("+("); p != std::string::npos) {
      // (offsets into the written value: {s} is one character longer than l / r)
      const size_t written = raw(k).find("+(");
      off = parse_vec(*line, value(k), s.substr(p + 1), k, static_cast<int>(written == std::string::npos ? 0 : written + 1));
      if (mirror) off.x = -off.x;
      s = s.substr(0, p);
    }
    glm::vec3 base;
    if (!s.empty() && s[0] == '@') {
      if (s == "@eye_center_l") base = head->eye_center_l;
      else if (s == "@eye_center_r") base = head->eye_center_r;
      else if (s == "@jaw_pivot") base = head->jaw_pivot;
      else if (s == "@neck_pivot") base = head->neck_pivot;
      else fail(k, "unknown pivot '" + s + "'");
    } else {
      auto it = head->skin.landmarks.find(s);
      if (it == head->skin.landmarks.end()) fail(k, "unknown landmark '" + s + "'");
      base = head->skin.points[it->second];
    }
    return base + off;
  }
  const surface::EdgeLoop& loop(const std::string& name, const std::string& k) const {
    const auto* l = head->skin.find_loop(name);
    if (!l) fail(k, "the head has no loop '" + name + "'");
    return *l;
  }
};

// 1 below the lip line, 0 above; the band widens beyond the middle of the mouth so the cheeks
// blend smoothly around the corners.
struct LipSplit {
  float y_line = 0.f, x_corner = 1.f;
  float lower(const glm::vec3& p) const {
    const float band = 0.1f + 0.6f * std::max(0.f, std::fabs(p.x) - 0.6f * x_corner);
    return smoothstep(band, -band, p.y - y_line);
  }
};

LipSplit lip_split(const surface::HeadModel& head) {
  const auto& s = head.skin;
  LipSplit ls;
  ls.y_line = 0.5f * (s.points[s.landmark("lip.upper_mid")].y + s.points[s.landmark("lip.lower_mid")].y);
  ls.x_corner = std::fabs(s.points[s.landmark("mouth.corner_l")].x);
  return ls;
}

void add_node(MuscleComponent& c, int v, const glm::vec3& d) {
  if (glm::length(d) < 1e-5f) return;
  c.nodes.push_back(v);
  c.full.push_back(d);
}

// The lip= key of a component: the field applies to the upper lip only (1), the lower lip only
// (-1) or everywhere (0), blended across the lip line.
struct LipMask {
  float lip = 0.f;
  LipSplit split;
  float operator()(const glm::vec3& p) const {
    if (lip == 0.f) return 1.f;
    const float w = split.lower(p);
    return lip > 0.f ? 1.f - w : w;
  }
};

// One function per force type (Waters' linear muscle, sheet, sphincter, point attraction or
// repulsion, rotation), each filling the component's nodes from the definition `d`.
void linear_field(const Def& d, const LipMask& mask, MuscleComponent& c) {
  const auto& P = d.head->skin.points;
  const int n = static_cast<int>(P.size());
  const glm::vec3 v1 = d.point("origin"), v2 = d.point("insertion");
  const float K = d.num("contraction");
  const float omega = d.positive("angle") * kPi / 180.f;
  const float rs = d.num("rs", glm::length(v2 - v1));
  const float rf = d.has("rf") ? d.num("rf") : rs + d.positive("falloff");
  if (!(rs > 0.f && rf > rs)) d.fail(d.has("rf") ? "rf" : d.has("rs") ? "rs" : "falloff", "need 0 < rs < rf");
  const glm::vec3 axis = glm::normalize(v2 - v1);
  for (int i = 0; i < n; ++i) {
    const glm::vec3 q = P[i] - v1;
    const float D = glm::length(q);
    if (D >= rf || D < 1e-4f) continue;
    const float mu = std::acos(std::clamp(glm::dot(axis, q) / D, -1.f, 1.f));
    if (mu >= omega) continue;
    const float A = std::cos(mu / omega * kPi / 2.f);
    const float R = D < rs ? std::cos((1.f - D / rs) * kPi / 2.f) : std::cos((D - rs) / (rf - rs) * kPi / 2.f);
    add_node(c, i, -K * A * R * mask(P[i]) * q / D);
  }
}

void sheet_field(const Def& d, const LipMask& mask, MuscleComponent& c) {
  const auto& P = d.head->skin.points;
  const int n = static_cast<int>(P.size());
  const glm::vec3 v1 = d.point("origin"), v2 = d.point("insertion");
  const float K = d.num("contraction"), width = d.positive("width"), reach = d.positive("reach");
  const float len = glm::length(v1 - v2);
  if (len < 1.f) d.fail("insertion", "origin and insertion coincide");
  const glm::vec3 dir = (v1 - v2) / len;
  for (int i = 0; i < n; ++i) {
    const glm::vec3 q = P[i] - v2;
    const float s = glm::dot(q, dir);
    const float perp = glm::length(q - s * dir);
    if (perp >= width || s >= len || s <= -reach) continue;
    const float wc = std::pow(std::cos(kPi / 2.f * perp / width), 2.f);
    const float wa = s >= 0.f ? std::cos(kPi / 2.f * s / len) : std::cos(kPi / 2.f * (-s / reach));
    add_node(c, i, K * wa * wc * mask(P[i]) * dir);
  }
}

void sphincter_field(const Def& d, const LipMask& mask, MuscleComponent& c) {
  const auto& P = d.head->skin.points;
  const int n = static_cast<int>(P.size());
  const glm::vec3 ctr = d.point("center");
  const float K = d.num("contraction"), lx = d.positive("lx"), ly = d.positive("ly");
  const float protrude = d.num("protrude", 0.f), hole = d.num("hole", 0.f), ring = d.num("ring", 0.f);
  if (hole < 0.f || hole >= 1.f) d.fail("hole", "hole must be 0..1");
  if (ring < 0.f || ring >= 1.f) d.fail("ring", "ring must be 0..1");
  if (ring > 0.f && hole > 0.f) d.fail("ring", "ring= and hole= exclude each other");
  // A ring's fibres lie in the lips, not in their lining: the mouth's tucked rings (inside the
  // mouth, behind the lip line, close to the centre but far out in the elliptic radius) only
  // follow through the skin. Pulled too, that small lining loop is squeezed by ~30 % of its
  // radius (the corners by ~18 %) until the lips buckle sideways and the symmetric solve is no
  // longer the stable one (AU18: 2.9 mm asymmetric and not converging, with or without the
  // teeth contact).
  std::vector<char> lining(n, 0);
  if (ring > 0.f)
    for (const auto& l : d.head->skin.loops)
      if (l.name.rfind("mouth.tuck", 0) == 0)
        for (int v : l.vertices) lining[v] = 1;
  for (int i = 0; i < n; ++i) {
    const glm::vec3 q = P[i] - ctr;
    if (q.z < -30.f) continue;  // only the front layer around the orifice
    const float rho = std::sqrt(q.x * q.x / (lx * lx) + q.y * q.y / (ly * ly));
    if (rho >= 1.f) continue;
    float f = 1.f - rho;
    const float push = f;  // the lips still go forward where the hole spares the pull
    if (hole > 0.f) f *= smoothstep(0.5f * hole, hole, rho);
    // A ring of fibres at normalised radius `ring` shortening: everything inside it draws in
    // in proportion to its radius (the orifice narrows as a whole, so the lip line shortens
    // evenly instead of buckling), and the pull fades outside it.
    if (ring > 0.f) f = rho < ring ? rho / ring : (1.f - rho) / (1.f - ring);
    const float r2 = std::sqrt(q.x * q.x + q.y * q.y);
    glm::vec3 pull(0.f);
    if (r2 > 1e-4f && !lining[i]) pull = -glm::vec3(q.x, q.y, 0.f) / r2 * std::min(1.f, r2 / 2.f);
    add_node(c, i, (K * f * pull + glm::vec3(0.f, 0.f, protrude * push)) * mask(P[i]));
  }
}

void point_field(const Def& d, ForceType type, const LipMask& mask, MuscleComponent& c) {
  const auto& P = d.head->skin.points;
  const int n = static_cast<int>(P.size());
  const glm::vec3 ctr = d.point("center");
  const float K = d.num("contraction"), r = d.positive("radius");
  const float sgn = type == ForceType::PointAttraction ? 1.f : -1.f;
  for (int i = 0; i < n; ++i) {
    const glm::vec3 q = ctr - P[i];
    const float D = glm::length(q);
    if (D >= r || D < 1e-4f) continue;
    const float w = std::pow(1.f - D * D / (r * r), 2.f);
    add_node(c, i, sgn * K * w * mask(P[i]) * q / D * std::min(1.f, D / 2.f));
  }
}

// A closing lid's travel beside a canthus. Elsewhere the upper margin turns down by tu of the
// gap to its partner on the lower margin and the lower one up by tl (tu + tl > 1: they meet and
// press). The closed margins pass through the canthi, which their tendons hold, so where a
// corner's height (across the lid's axis) lies between the two partners, the upper one reaching
// it after the share c of the gap, they meet there instead: the share of the travel turns from c
// at the pair next to the corner to tu / (tu + tl) over kCanthusBlendMm of margin, and so does the
// pressing overlap. Meeting at tu / (tu + tl) took the upper margin's vertex beside the inner
// canthus 5-6 degrees below it, and the skin between them turned over in every blink.
constexpr float kCanthusBlendMm = 5.f;
void up_down_at_corner(float c, float from_corner_mm, float* up, float* down) {
  const float total = *up + *down;
  if (!(c > 0.f && c < 1.f) || total <= 0.f) return;
  const float share = *up / total;
  const float s = std::clamp(from_corner_mm / kCanthusBlendMm, 0.f, 1.f), w = s * s * (3.f - 2.f * s);
  const float meet = c + (share - c) * w, scale = 1.f + (total - 1.f) * w;
  *up = meet * scale;
  *down = (1.f - meet) * scale;
}

void rotation_field(const Def& d, const LipSplit& split, MuscleComponent& c) {
  const auto& P = d.head->skin.points;
  const int n = static_cast<int>(P.size());
  const Line& L = *d.line;
  c.pivot = d.point("pivot");
  c.axis = d.dir("axis");
  const glm::vec3 a = c.axis;
  const glm::vec3 ez = glm::normalize(glm::vec3(0, 0, 1) - a.z * a);
  const glm::vec3 ey = glm::cross(ez, a);
  auto beta = [&](const glm::vec3& p) { const glm::vec3 v = p - c.pivot; return std::atan2(glm::dot(v, ey), glm::dot(v, ez)); };
  // The turn that brings p down to q's height across the axis (p's angle less the front one at
  // that height); NaN when p's circle about the axis does not reach it.
  auto turn_to_height = [&](const glm::vec3& p, const glm::vec3& q) {
    const glm::vec3 v = p - c.pivot;
    const float r = std::hypot(glm::dot(v, ey), glm::dot(v, ez)), h = glm::dot(q - c.pivot, ey);
    return std::fabs(h) < r ? beta(p) - std::asin(h / r) : std::numeric_limits<float>::quiet_NaN();
  };
  if (d.has("lid")) {
    const std::string lid = d.text("lid");
    const float tu = d.num("travel_upper"), tl = d.num("travel_lower");
    std::vector<float> fall;
    {
      const std::string& f = d.raw("ring_falloff");
      for (size_t start = 0; start <= f.size();) {
        const size_t comma = std::min(f.find(',', start), f.size());
        fall.push_back(parse_float(L, d.value("ring_falloff"), f.substr(start, comma - start), "ring_falloff",
                                   static_cast<int>(start)));
        start = comma + 1;
      }
    }
    const auto& ring0 = d.loop(lid + ".ring0", "lid").vertices;
    const int N = static_cast<int>(ring0.size());
    const int ka = ring_position(ring0, d.head->skin.landmark(lid + ".inner"));
    const int kb = ring_position(ring0, d.head->skin.landmark(lid + ".outer"));
    if (ka < 0 || kb < 0) d.fail("lid", "the corners of '" + lid + "' are not on its ring0");
    if (d.has("closes")) {
      if (d.raw("closes") != "yes" && d.raw("closes") != "no") d.fail("closes", "closes= must be yes or no");
      c.closes = d.raw("closes") == "yes";
    }
    std::vector<float> spoke(N, 0.f);
    try {
      const auto* judge = d.head->skin.find_loop(lid + ".ring2");
      const auto pairs = ring_upper_lower_pairs(ring0, ka, kb, P, judge ? judge->vertices : std::vector<int>{});
      // Distance along the upper margin from the pair next to each corner (pairs run from ka).
      std::vector<float> from_a(pairs.size(), 0.f), from_b(pairs.size(), 0.f);
      for (size_t i = 1; i < pairs.size(); ++i)
        from_a[i] = from_a[i - 1] + glm::length(P[ring0[pairs[i].first]] - P[ring0[pairs[i - 1].first]]);
      for (size_t i = 0; i < pairs.size(); ++i) from_b[i] = from_a.back() - from_a[i];
      for (size_t i = 0; i < pairs.size(); ++i) {
        const auto [ku, kl] = pairs[i];
        const glm::vec3 pu = P[ring0[ku]];
        const float gap = std::max(0.f, beta(pu) - beta(P[ring0[kl]]));
        float up = tu, down = tl;
        if (c.closes && gap > 0.f)
          up_down_at_corner(turn_to_height(pu, P[ring0[from_a[i] <= from_b[i] ? ka : kb]]) / gap,
                            std::min(from_a[i], from_b[i]), &up, &down);
        spoke[ku] = gap * up;
        spoke[kl] = -gap * down;
      }
    } catch (const std::invalid_argument& e) {
      d.fail("lid", std::string(e.what()));
    }
    auto apply_ring = [&](const std::string& name, float w) {
      const auto& ring = d.loop(name, "lid").vertices;
      if (static_cast<int>(ring.size()) != N) d.fail("lid", "loop '" + name + "' has another spoke count than ring0");
      for (int k = 0; k < N; ++k)
        if (std::fabs(spoke[k] * w) > 1e-6f) { c.nodes.push_back(ring[k]); c.angle.push_back(spoke[k] * w); }
    };
    for (size_t r = 0; r < fall.size(); ++r) {
      const std::string name = lid + ".ring" + std::to_string(r);
      if (d.head->skin.find_loop(name)) apply_ring(name, fall[r]);
    }
    if (d.head->skin.find_loop(lid + ".tuck")) apply_ring(lid + ".tuck", fall.empty() ? 1.f : fall[0]);
    c.max_angle = 0.f;
    c.lid = lid;
    if (d.has("shell") && !c.closes) d.fail("shell", "shell= needs closes=yes");
    if (c.closes) {
      const float shell = d.num("shell", 0.f);
      if (shell < 0.f || shell != std::floor(shell)) d.fail("shell", "shell must be a whole number of rings");
      std::vector<int> held;
      for (int r = 0; r < static_cast<int>(shell); ++r)
        if (const auto* l = d.head->skin.find_loop(lid + ".ring" + std::to_string(r))) held.insert(held.end(), l->vertices.begin(), l->vertices.end());
      if (shell >= 1.f)
        if (const auto* l = d.head->skin.find_loop(lid + ".tuck")) held.insert(held.end(), l->vertices.begin(), l->vertices.end());
      for (int v : c.nodes) c.hold.push_back(std::find(held.begin(), held.end(), v) != held.end() ? 1.f : 0.f);
    }
  } else {
    const float angle = d.num("angle") * kPi / 180.f;
    const glm::vec3 zc = d.point("zone_center"), zr = d.radii("zone_radii");
    const bool use_split = d.has("split");
    if (use_split && d.raw("split") != "mouth") d.fail("split", "split= must be mouth");
    for (int i = 0; i < n; ++i) {
      const glm::vec3 q = (P[i] - zc) / zr;
      float w = std::clamp(2.f * (1.f - glm::dot(q, q)), 0.f, 1.f);
      if (use_split) w *= split.lower(P[i]);
      if (w > 1e-5f) { c.nodes.push_back(i); c.angle.push_back(angle * w); }
    }
    c.max_angle = angle;
    if (d.has("closes") || d.has("shell")) d.fail(d.has("closes") ? "closes" : "shell", "closes= and shell= need lid=");
    if (d.has("seal")) {
      if (d.raw("seal") != "yes" && d.raw("seal") != "no") d.fail("seal", "seal= must be yes or no");
      c.seal = d.raw("seal") == "yes";
    }
  }
}

MuscleComponent build_component(const Def& d, ForceType type) {
  MuscleComponent c;
  c.type = type;
  LipMask mask;  // 0 none, 1 upper lip only, -1 lower lip only
  if (d.has("lip")) {
    const std::string v = d.raw("lip");
    if (v == "upper") mask.lip = 1.f;
    else if (v == "lower") mask.lip = -1.f;
    else d.fail("lip", "lip= must be upper or lower");
  }
  mask.split = lip_split(*d.head);
  switch (type) {
    case ForceType::Linear: linear_field(d, mask, c); break;
    case ForceType::Sheet: sheet_field(d, mask, c); break;
    case ForceType::Sphincter: sphincter_field(d, mask, c); break;
    case ForceType::PointAttraction:
    case ForceType::PointRepulsion: point_field(d, type, mask, c); break;
    case ForceType::Rotation: rotation_field(d, mask.split, c); break;
  }
  // A field that reaches no skin vertex would move nothing, silently: a point placed off the skin
  // or a zone too narrow, and a muscle the AU table drives in vain.
  if (c.nodes.empty()) {
    const char* at = type == ForceType::Linear || type == ForceType::Sheet ? "insertion"
                     : type != ForceType::Rotation                        ? "center"
                     : d.has("lid")                                       ? "lid"
                                                                          : "zone_center";
    d.fail(at, "this field reaches no skin vertex" + std::string(d.side.empty() ? "" : " on side " + d.side) +
                   ", so it would move nothing: move its points onto the skin or widen its zone");
  }
  return c;
}

ForceType parse_type(const Line& l, const Token& t) {
  const std::string& s = t.text;
  if (s == "point_attraction") return ForceType::PointAttraction;
  if (s == "point_repulsion") return ForceType::PointRepulsion;
  if (s == "linear") return ForceType::Linear;
  if (s == "sheet") return ForceType::Sheet;
  if (s == "sphincter") return ForceType::Sphincter;
  if (s == "rotation") return ForceType::Rotation;
  l.fail(t, "unknown force type '" + s + "'");
}

const std::vector<std::string>& known_keys() {
  static const std::vector<std::string> k{"origin", "insertion", "angle", "rs", "rf", "falloff", "contraction", "width",
                                          "reach", "center", "lx", "ly", "protrude", "hole", "radius", "pivot", "axis",
                                          "lid", "travel_upper", "travel_lower", "ring_falloff", "zone_center",
                                          "zone_radii", "split", "drives", "lip", "seal", "closes", "shell", "ring"};
  return k;
}

// Names a table line may use: exact, or a base name standing for both sides.
std::vector<int> resolve_names(const MuscleSystem& ms, const Line& l, const Token& t) {
  const std::string& name = t.text;
  if (int i = ms.find(name); i >= 0) return {i};
  const int a = ms.find(name + "_l"), b = ms.find(name + "_r");
  if (a >= 0 && b >= 0) return {a, b};
  l.fail(t, "unknown muscle '" + name + "'");
}

}  // namespace

int ring_position(const std::vector<int>& ring, int v) {
  auto it = std::find(ring.begin(), ring.end(), v);
  return it == ring.end() ? -1 : static_cast<int>(it - ring.begin());
}

std::vector<std::pair<int, int>> ring_upper_lower_pairs(const std::vector<int>& ring, int a, int b,
                                                        const std::vector<glm::vec3>& points,
                                                        const std::vector<int>& judge) {
  const int n = static_cast<int>(ring.size());
  if (a < 0 || b < 0 || a >= n || b >= n || a == b) throw std::invalid_argument("ring corners out of range");
  const int fwd = (b - a + n) % n, back = (a - b + n) % n;
  if (fwd != back) throw std::invalid_argument("ring halves differ in length");
  const std::vector<int>& by = judge.size() == ring.size() ? judge : ring;
  std::vector<std::pair<int, int>> out;
  float yf = 0.f, yb = 0.f;
  for (int i = 1; i < fwd; ++i) {
    const int pf = (a + i) % n, pb = (a - i + n) % n;
    yf += points[by[pf]].y;
    yb += points[by[pb]].y;
    out.push_back({pf, pb});
  }
  if (yb > yf)
    for (auto& pr : out) std::swap(pr.first, pr.second);
  return out;
}

const char* force_type_name(ForceType t) {
  switch (t) {
    case ForceType::PointAttraction: return "point_attraction";
    case ForceType::PointRepulsion: return "point_repulsion";
    case ForceType::Linear: return "linear";
    case ForceType::Sheet: return "sheet";
    case ForceType::Sphincter: return "sphincter";
    case ForceType::Rotation: return "rotation";
  }
  return "?";
}

int MuscleSystem::find(const std::string& name) const {
  for (size_t i = 0; i < muscles.size(); ++i)
    if (muscles[i].name == name) return static_cast<int>(i);
  return -1;
}

std::vector<float> MuscleSystem::apply_links(const std::vector<float>& a) const {
  std::vector<float> out(a);
  for (size_t i = 0; i < out.size(); ++i) {
    float s = a[i];
    for (auto [j, w] : links[i]) s += w * a[j];
    out[i] = std::min(1.f, s);
  }
  return out;
}

std::vector<float> MuscleSystem::activations(const FacePose& pose) const {
  std::vector<float> a(muscles.size(), 0.f);
  for (int au = 1; au < kMaxAu; ++au) {
    const float x = std::clamp(std::isfinite(pose.au[au]) ? pose.au[au] : 0.f, 0.f, 1.f);
    if (x <= 0.f) continue;
    for (auto [m, w] : au_table[au]) a[m] += w * x;
  }
  for (auto& v : a) v = std::min(1.f, v);
  return apply_links(a);
}

void MuscleSystem::displacements(const std::vector<float>& a, const std::vector<glm::vec3>& rest,
                                 std::vector<glm::vec3>& anchor, std::vector<glm::vec3>& force,
                                 std::vector<float>* hold) const {
  anchor.assign(vertex_count, glm::vec3(0.f));
  force.assign(vertex_count, glm::vec3(0.f));
  if (hold) hold->assign(vertex_count, 0.f);
  auto activation = [&](size_t m) { return m < a.size() ? a[m] : 0.f; };
  // Closing lids first: how far each lid is closed (the largest closing activation on it) and how
  // strongly its shell holds each node.
  std::map<std::string, float> closed;
  std::vector<float> held;
  for (size_t m = 0; m < muscles.size(); ++m) {
    const float act = std::min(1.f, activation(m));
    if (!(act > 0.f)) continue;
    for (const auto& c : muscles[m].components) {
      if (!c.closes) continue;
      closed[c.lid] = std::max(closed[c.lid], act);
      if (held.empty()) held.assign(vertex_count, 0.f);
      for (size_t k = 0; k < c.nodes.size(); ++k) held[c.nodes[k]] = std::max(held[c.nodes[k]], act * c.hold[k]);
    }
  }
  auto lid_scale = [&](const MuscleComponent& c) {
    if (c.lid.empty() || c.closes || closed.empty()) return 1.f;
    const auto it = closed.find(c.lid);
    return it == closed.end() ? 1.f : 1.f - it->second;
  };
  auto same_hinge = [](const MuscleComponent& x, const MuscleComponent& y) {
    return glm::distance(x.pivot, y.pivot) < 1e-3f && glm::dot(x.axis, y.axis) > 0.9999f;
  };
  for (size_t m = 0; m < muscles.size(); ++m) {
    const float act = activation(m);
    if (!(act > 0.f)) continue;
    for (const auto& c : muscles[m].components) {
      if (c.type == ForceType::Rotation) {
        if (c.seal) continue;  // below, once every opening is known
        const float turn = act * lid_scale(c);
        if (!(turn > 0.f)) continue;
        for (size_t k = 0; k < c.nodes.size(); ++k) {
          const int v = c.nodes[k];
          const glm::vec3 r = rest[v] - c.pivot;
          anchor[v] += rotate(r, c.axis, turn * c.angle[k]) - r;
        }
      } else {
        for (size_t k = 0; k < c.nodes.size(); ++k) force[c.nodes[k]] += act * c.full[k];
      }
    }
  }
  // The shell's nodes follow the shell, not the forces on their skin (brows pulling the lid up).
  if (!held.empty())
    for (int v = 0; v < vertex_count; ++v)
      if (held[v] > 0.f) force[v] *= 1.f - held[v];
  if (hold && !held.empty()) *hold = held;
  // Seals take back at most the opening the other rotations about their hinge give each node.
  std::vector<float> opened;
  for (size_t m = 0; m < muscles.size(); ++m) {
    const float act = activation(m);
    if (!(act > 0.f)) continue;
    for (const auto& s : muscles[m].components) {
      if (s.type != ForceType::Rotation || !s.seal) continue;
      opened.assign(vertex_count, 0.f);
      for (size_t o = 0; o < muscles.size(); ++o)
        for (const auto& c : muscles[o].components)
          if (c.type == ForceType::Rotation && !c.seal && same_hinge(c, s) && activation(o) > 0.f)
            for (size_t k = 0; k < c.nodes.size(); ++k) opened[c.nodes[k]] += activation(o) * c.angle[k];
      for (size_t k = 0; k < s.nodes.size(); ++k) {
        const int v = s.nodes[k];
        const float want = act * s.angle[k];
        // Only the part that turns against this node's opening, and no more than all of it.
        const float take = want * opened[v] < 0.f ? std::copysign(std::min(std::fabs(want), std::fabs(opened[v])), want) : 0.f;
        if (take == 0.f) continue;
        const glm::vec3 r = rest[v] - s.pivot;
        anchor[v] += rotate(r, s.axis, opened[v] + take) - rotate(r, s.axis, opened[v]);
      }
    }
  }
}

float MuscleSystem::jaw_angle(const std::vector<float>& a) const {
  float t = 0.f;
  for (size_t m = 0; m < muscles.size() && m < a.size(); ++m)
    if (muscles[m].drives == "jaw")
      for (const auto& c : muscles[m].components) t += a[m] * c.max_angle;
  return t;
}

std::vector<bool> MuscleSystem::influenced() const {
  std::vector<bool> out(vertex_count, false);
  for (const auto& m : muscles)
    for (const auto& c : m.components)
      for (int v : c.nodes) out[v] = true;
  return out;
}

MuscleFiles default_muscle_files() {
  return {data_file("tables/muscles.tsv"), data_file("tables/au_muscles.tsv"), data_file("tables/muscle_links.tsv")};
}

MuscleSystem parse_muscle_system(const surface::HeadModel& head, const std::string& mt, const std::string& at,
                                 const std::string& lt, const std::string& mf, const std::string& af,
                                 const std::string& lf) {
  MuscleSystem ms;
  ms.vertex_count = head.skin.vertex_count();
  LineReader muscles(mt, mf);
  std::vector<Line> mlines;  // kept: a Def points at its line
  for (Line l; muscles.next(l);) mlines.push_back(std::move(l));
  for (const Line& l : mlines) {
    if (l.size() < 3) l.fail("expected: name side type key=value...", l.end_column());
    const std::string& base = l[0].text;
    const std::string& side = l[1].text;
    const ForceType type = parse_type(l, l[2]);
    if (side != "LR" && side != "M") l.fail(l[1], "side must be LR or M, not '" + side + "'");
    Def d;
    d.line = &l;
    d.head = &head;
    for (size_t t = 3; t < l.size(); ++t) {
      auto [key, value] = l.key_value(l[t]);
      if (std::find(known_keys().begin(), known_keys().end(), key.text) == known_keys().end())
        l.fail(key, "unknown key '" + key.text + "'");
      if (d.kv.count(key.text)) l.fail(key, "key '" + key.text + "' given twice");
      if (side == "M" && value.text.find("{s}") != std::string::npos)
        l.fail(value, "a midline muscle cannot use {s}");
      d.kv[key.text] = value;
    }
    std::vector<std::pair<std::string, bool>> sides;
    if (side == "LR") sides = {{"l", false}, {"r", true}};
    else sides = {{"", false}};
    for (auto [s, mirror] : sides) {
      d.side = s;
      d.mirror = mirror;
      const std::string name = s.empty() ? base : base + "_" + s;
      int idx = ms.find(name);
      if (idx < 0) {
        ms.muscles.push_back({name, {}, {}});
        idx = static_cast<int>(ms.muscles.size()) - 1;
      }
      ms.muscles[idx].components.push_back(build_component(d, type));
      if (d.has("drives")) {
        if (d.raw("drives") != "jaw") d.fail("drives", "drives= must be jaw");
        ms.muscles[idx].drives = "jaw";
      }
    }
  }
  if (ms.muscles.empty()) throw InputError(mf, 0, "no muscles defined");
  LineReader aus(at, af);
  for (Line l; aus.next(l);) {
    if (l.size() != 3) l.fail("expected: AU muscle weight", l.size() < 3 ? l.end_column() : l[3].column);
    const int au = static_cast<int>(integer_in(l, l[0], "AU", 1, kMaxAu - 1));
    const float w = real_in(l, l[2], "weight", 0.f, 1.f);
    for (int m : resolve_names(ms, l, l[1])) ms.au_table[au].push_back({m, w});
  }
  ms.links.assign(ms.muscles.size(), {});
  LineReader links(lt, lf);
  for (Line l; links.next(l);) {
    if (l.size() != 4) l.fail("expected: muscle_a -> | <-> muscle_b L", l.size() < 4 ? l.end_column() : l[4].column);
    const std::string& op = l[1].text;
    if (op != "->" && op != "<->") l.fail(l[1], "link must be -> or <->, not '" + op + "'");
    const float w = real_in(l, l[3], "link", 0.f, 1.f);
    auto a = resolve_names(ms, l, l[0]);
    auto b = resolve_names(ms, l, l[2]);
    // Pair sides: same side when both are sided, a midline muscle with each side.
    std::vector<std::pair<int, int>> pairs;
    if (a.size() == b.size()) for (size_t k = 0; k < a.size(); ++k) pairs.push_back({a[k], b[k]});
    else for (int x : a) for (int y : b) pairs.push_back({x, y});
    for (auto [x, y] : pairs) {
      if (x == y) l.fail(l[2], "a muscle cannot link to itself");
      ms.links[y].push_back({x, w});
      if (op == "<->") ms.links[x].push_back({y, w});
    }
  }
  return ms;
}

MuscleSystem load_muscle_system(const surface::HeadModel& head, const MuscleFiles& f) {
  return parse_muscle_system(head, read_text_file(f.muscles), read_text_file(f.au_table), read_text_file(f.links),
                             f.muscles.string(), f.au_table.string(), f.links.string());
}

}  // namespace mien::anim
