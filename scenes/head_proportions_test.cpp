// Proportions of the generated neutral head against the anthropometric table
// (scenes/head/anthropometry.tsv, each row with its published source), measured on the
// subdivided surface the renderer sees: the eye opening as seen from the front (lid margins
// against the iris), lid thickness and crease, caruncle, lashes, and the brows.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "core/files.h"
#include "core/math.h"
#include "scenes/head_generator.h"
#include "scenes/head_shape.h"
#include "surface/subdivision.h"

namespace mien::scenes {
namespace {

using surface::ControlMesh;
using surface::Part;
using surface::RefinedMesh;

const surface::HeadModel& head() {
  static const surface::HeadModel h = generate_head({});
  return h;
}
const Anthropometry& table() {
  static const Anthropometry t = load_anthropometry(data_file("head/anthropometry.tsv"));
  return t;
}
float mean(const char* key) { return table().mixed(key, 0.5f); }

RefinedMesh refine(const ControlMesh& m, int level = 2) {
  surface::SubdivOptions o;
  o.level = level;
  surface::Subdivider s(m, o);
  return s.evaluate(m.points);
}
const RefinedMesh& skin() {
  static const RefinedMesh r = refine(head().skin);
  return r;
}
const ControlMesh& part(const std::string& name) {
  for (const auto& p : head().parts)
    if (p.mesh.name == name) return p.mesh;
  throw std::runtime_error("no part " + name);
}
glm::vec3 at(const std::string& lm) { return head().skin.points[head().skin.landmark(lm)]; }

// Front view (orthographic along -Z) of a window of the face: the highest z per 0.1 mm cell.
struct Depth {
  float x0, y0, step = 0.1f;
  int nx, ny;
  std::vector<float> z;
  std::vector<Part> part;  // of the front-most surface per cell
  Depth(float cx, float cy, float half_w, float half_h)
      : x0(cx - half_w), y0(cy - half_h), nx(static_cast<int>(2 * half_w / 0.1f)), ny(static_cast<int>(2 * half_h / 0.1f)),
        z(static_cast<size_t>(nx * ny), -std::numeric_limits<float>::infinity()), part(z.size(), Part::Skin) {}
  float& cell(int i, int j) { return z[static_cast<size_t>(j * nx + i)]; }
  float get(float x, float y) const {
    const int i = static_cast<int>((x - x0) / step), j = static_cast<int>((y - y0) / step);
    if (i < 0 || j < 0 || i >= nx || j >= ny) return -std::numeric_limits<float>::infinity();
    return z[static_cast<size_t>(j * nx + i)];
  }
  Part part_at(float x, float y) const {
    const int i = static_cast<int>((x - x0) / step), j = static_cast<int>((y - y0) / step);
    if (i < 0 || j < 0 || i >= nx || j >= ny) return Part::Skin;
    return part[static_cast<size_t>(j * nx + i)];
  }
  void raster(const RefinedMesh& m, float z_min, bool (*keep)(Part) = nullptr) {
    for (size_t t = 0; t < m.triangle_count(); ++t) {
      if (keep && !keep(m.tri_parts[t])) continue;
      const glm::vec3 a = m.P[m.indices[3 * t]], b = m.P[m.indices[3 * t + 1]], c = m.P[m.indices[3 * t + 2]];
      if (a.z < z_min && b.z < z_min && c.z < z_min) continue;
      const int i0 = std::max(0, static_cast<int>((std::min({a.x, b.x, c.x}) - x0) / step));
      const int i1 = std::min(nx - 1, static_cast<int>((std::max({a.x, b.x, c.x}) - x0) / step) + 1);
      const int j0 = std::max(0, static_cast<int>((std::min({a.y, b.y, c.y}) - y0) / step));
      const int j1 = std::min(ny - 1, static_cast<int>((std::max({a.y, b.y, c.y}) - y0) / step) + 1);
      const float det = (b.y - c.y) * (a.x - c.x) + (c.x - b.x) * (a.y - c.y);
      if (std::fabs(det) < 1e-12f) continue;
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) {
          const float x = x0 + (i + 0.5f) * step, y = y0 + (j + 0.5f) * step;
          const float l0 = ((b.y - c.y) * (x - c.x) + (c.x - b.x) * (y - c.y)) / det;
          const float l1 = ((c.y - a.y) * (x - c.x) + (a.x - c.x) * (y - c.y)) / det;
          const float l2 = 1.f - l0 - l1;
          if (l0 < -1e-4f || l1 < -1e-4f || l2 < -1e-4f) continue;
          if (const float zz = l0 * a.z + l1 * b.z + l2 * c.z; zz > cell(i, j)) {
            cell(i, j) = zz;
            part[static_cast<size_t>(j * nx + i)] = m.tri_parts[t];
          }
        }
    }
  }
};

// The left eye as seen from the front.
struct EyeView {
  glm::vec3 c;            // eyeball centre (the pupil centre's x, y in primary gaze)
  float iris_r = 0;       // visible iris radius
  float y_upper = 0, y_lower = 0;  // lid margins at the pupil's column
  float x_inner = 0, x_outer = 0;  // corners of the opening
  float height_max = 0;   // tallest opening over the columns
  int caruncle_cells = 0;  // caruncle visible in the opening (0.01 mm^2 cells)
};

const EyeView& eye() {
  static const EyeView v = [] {
    EyeView e;
    e.c = head().eye_center_l;
    const RefinedMesh ball = refine(part("eye_l")), cornea = refine(part("cornea_l")), car = refine(part("caruncle_l"));
    for (size_t t = 0; t < ball.triangle_count(); ++t)
      if (ball.tri_parts[t] == Part::Iris)
        for (int k = 0; k < 3; ++k) {
          const glm::vec3 p = ball.P[ball.indices[3 * t + k]];
          e.iris_r = std::max(e.iris_r, std::hypot(p.x - e.c.x, p.y - e.c.y));
        }
    Depth sk(e.c.x, e.c.y, 24.f, 16.f), eb(e.c.x, e.c.y, 24.f, 16.f), cr(e.c.x, e.c.y, 24.f, 16.f);
    sk.raster(skin(), e.c.z);
    eb.raster(ball, e.c.z);
    eb.raster(cornea, e.c.z);
    cr.raster(car, e.c.z);
    auto open = [&](float x, float y) { return std::max(eb.get(x, y), cr.get(x, y)) > sk.get(x, y); };
    float y = e.c.y;
    while (open(e.c.x, y + 0.05f) && y < e.c.y + 15.f) y += 0.05f;
    e.y_upper = y;
    y = e.c.y;
    while (open(e.c.x, y - 0.05f) && y > e.c.y - 15.f) y -= 0.05f;
    e.y_lower = y;
    // The opening: flood fill from the pupil centre.
    std::vector<char> seen(sk.z.size(), 0);
    std::vector<int> stack{static_cast<int>((e.c.y - sk.y0) / sk.step) * sk.nx + static_cast<int>((e.c.x - sk.x0) / sk.step)};
    e.x_inner = e.x_outer = e.c.x;
    std::vector<float> lo(sk.nx, 1e9f), hi(sk.nx, -1e9f);
    while (!stack.empty()) {
      const int id = stack.back();
      stack.pop_back();
      if (seen[id]) continue;
      seen[id] = 1;
      const int i = id % sk.nx, j = id / sk.nx;
      const float px = sk.x0 + (i + 0.5f) * sk.step, py = sk.y0 + (j + 0.5f) * sk.step;
      if (!open(px, py)) continue;
      if (cr.get(px, py) > std::max(eb.get(px, py), sk.get(px, py))) ++e.caruncle_cells;
      e.x_inner = std::min(e.x_inner, px);
      e.x_outer = std::max(e.x_outer, px);
      lo[i] = std::min(lo[i], py);
      hi[i] = std::max(hi[i], py);
      if (i > 0) stack.push_back(id - 1);
      if (i + 1 < sk.nx) stack.push_back(id + 1);
      if (j > 0) stack.push_back(id - sk.nx);
      if (j + 1 < sk.ny) stack.push_back(id + sk.nx);
    }
    for (int i = 0; i < sk.nx; ++i) e.height_max = std::max(e.height_max, hi[i] - lo[i]);
    std::printf("eye: fissure %.1f x %.1f mm (max %.1f), MRD1 %.1f, MRD2 %.1f, iris %.1f mm, caruncle %.2f mm2\n",
                e.x_outer - e.x_inner, e.y_upper - e.y_lower, e.height_max, e.y_upper - e.c.y, e.c.y - e.y_lower,
                2 * e.iris_r, 0.01f * e.caruncle_cells);
    return e;
  }();
  return v;
}

TEST(HeadProportions, PalpebralFissureWidthAndHeight) {
  const EyeView& e = eye();
  // Width: the table's eye width ((outer - inner canthal distance) / 2); published adult means
  // 26-34 mm. Height at the pupil: MRD1 + MRD2 (Malik 2022: 10.04 mm).
  const float want_w = 0.5f * (mean("outer_eye_distance") - mean("inner_eye_distance"));
  const float canthi = at("eye_l.outer").x - at("eye_l.inner").x;  // where the lid margins meet
  EXPECT_NEAR(canthi, want_w, 0.08f * want_w);
  // From the front the eye (globe and caruncle) fills most of it: a 24 mm globe cannot show
  // at the last millimetres of the corners, which wrap around it.
  EXPECT_GT(e.x_outer - e.x_inner, 0.75f * canthi);
  EXPECT_LT(e.x_outer - e.x_inner, canthi + 1.f);
  EXPECT_NEAR(e.y_upper - e.y_lower, mean("mrd1") + mean("mrd2"), 1.2f);
  EXPECT_LT(e.height_max, 13.f);
}

TEST(HeadProportions, UpperLidCoversTheTopOfTheIrisLowerLidAtTheLimbus) {
  const EyeView& e = eye();
  EXPECT_NEAR(2 * e.iris_r, 11.7f, 0.6f);  // white-to-white corneal diameter
  EXPECT_NEAR(e.y_upper - e.c.y, mean("mrd1"), 0.7f);
  EXPECT_NEAR(e.c.y - e.y_lower, mean("mrd2"), 0.7f);
  const float cover = e.c.y + e.iris_r - e.y_upper;  // iris hidden under the upper lid
  EXPECT_GE(cover, 0.8f);
  EXPECT_LE(cover, 2.3f);
  EXPECT_NEAR(e.y_lower, e.c.y - e.iris_r, 1.f);  // lower lid at the lower limbus
}

TEST(HeadProportions, LidsHaveThicknessAndTheUpperLidACrease) {
  const ControlMesh& m = head().skin;
  const auto* margin = m.find_loop("eye_l.ring0");
  const auto* tuck = m.find_loop("eye_l.tuck");
  ASSERT_NE(margin, nullptr);
  ASSERT_NE(tuck, nullptr);
  const int top = m.landmark("eye_l.upper_lid");
  const auto it = std::find(margin->vertices.begin(), margin->vertices.end(), top);
  ASSERT_NE(it, margin->vertices.end());
  const float thick = glm::length(m.points[top] - m.points[tuck->vertices[static_cast<size_t>(it - margin->vertices.begin())]]);
  EXPECT_GE(thick, 1.5f);
  EXPECT_LE(thick, 3.f);
  // The crease: along the pupil's column above the margin, the skin's front profile bends
  // inward (largest d2z/dy2) at the crease height.
  const EyeView& e = eye();
  Depth sk(e.c.x, e.c.y + 10.f, 2.f, 12.f);
  sk.raster(skin(), e.c.z);
  float best = -1e9f, y_best = 0.f;
  for (float y = e.y_upper + 3.f; y < e.y_upper + 13.f; y += 0.1f) {
    const float h = 0.6f;
    const float d2 = (sk.get(e.c.x, y + h) - 2 * sk.get(e.c.x, y) + sk.get(e.c.x, y - h)) / (h * h);
    if (d2 > best) { best = d2; y_best = y; }
  }
  std::printf("lid: thickness %.1f mm, crease %.1f mm above the margin (d2z %.2f /mm)\n", thick, y_best - e.y_upper, best);
  EXPECT_NEAR(y_best - e.y_upper, mean("lid_crease"), 2.f);
  EXPECT_GT(best, 0.05f);
}

TEST(HeadProportions, CaruncleFillsTheInnerCornerAndLashesLineTheLids) {
  const EyeView& e = eye();
  EXPECT_GT(e.caruncle_cells * 0.01f, 1.f);  // > 1 mm^2 of it shows
  const ControlMesh& m = head().skin;
  const auto* margin = m.find_loop("eye_l.ring0");
  int upper = 0, lower = 0;
  size_t off = 0;
  for (int f = 0; f < m.face_count(); ++f) {
    if (m.face_parts[f] == Part::Lash) {
      glm::vec3 c(0.f);
      float dmin = 1e9f;
      for (int k = 0; k < m.face_vertex_counts[f]; ++k) {
        const glm::vec3 p = m.points[m.face_vertex_indices[off + k]];
        c += p / static_cast<float>(m.face_vertex_counts[f]);
        for (int v : margin->vertices) dmin = std::min(dmin, glm::length(p - m.points[v]));
      }
      if (c.x > 0.f) {
        EXPECT_LT(dmin, 0.01f);  // on the margin
        (c.y > e.c.y ? upper : lower) += 1;
      }
    }
    off += m.face_vertex_counts[f];
  }
  EXPECT_GE(upper, 8);
  EXPECT_GE(lower, 2);
  EXPECT_GT(upper, lower);
}

// The young lower lid passes into the cheek without a trough: under the pupil, the lid-cheek
// junction lies at most 2.6 mm behind the cheek 30 mm under the eye's centre (2.0 on the default
// head). Without the soft tissue over the lower orbital rim (sculpt.tsv infraorbital_fill) it lay
// 3.2 mm behind it, 20 mm under the eye's centre, a
// trough whose downward-facing skin the key light missed: dark circles at rest. (A tear trough
// is a sign of age: scenes/head/ageing.tsv.)
TEST(HeadProportions, LowerLidPassesIntoTheCheekWithoutATrough) {
  const EyeView& e = eye();
  Depth d(e.c.x, e.c.y - 18.f, 2.f, 14.f);
  d.raster(skin(), e.c.z - 20.f);
  const float cheek = d.get(e.c.x, e.c.y - 30.f);
  float deepest = std::numeric_limits<float>::infinity(), at_y = 0.f;
  for (float y = e.y_lower - 4.f; y > e.c.y - 28.f; y -= 0.2f)
    if (const float z = d.get(e.c.x, y); z < deepest) deepest = z, at_y = y;
  std::printf("lid-cheek junction: %.2f mm behind the cheek, %.1f mm under the eye's centre\n", cheek - deepest, e.c.y - at_y);
  ASSERT_TRUE(std::isfinite(cheek) && std::isfinite(deepest));
  EXPECT_LT(cheek - deepest, 2.6f);
}

TEST(HeadProportions, BrowsSitAboveTheLimbusAsMeasured) {
  // Lower edge of the eyebrow over the pupil, above the lower limbus (ILB).
  const EyeView& e = eye();
  const RefinedMesh& s = skin();
  float lo = 1e9f, hi = -1e9f;
  for (size_t t = 0; t < s.triangle_count(); ++t) {
    if (s.tri_parts[t] != Part::Brow) continue;
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 p = s.P[s.indices[3 * t + k]];
      if (std::fabs(p.x - e.c.x) < 1.f) { lo = std::min(lo, p.y); hi = std::max(hi, p.y); }
    }
  }
  ASSERT_LT(lo, hi);
  const float ilb = lo - (e.c.y - e.iris_r);
  const float chin = at("chin").y;
  std::printf("brow: ILB %.1f mm, band %.1f mm tall, brow centre to eye %.1f %% of eye-chin\n", ilb, hi - lo,
              100.f * (0.5f * (lo + hi) - e.c.y) / (e.c.y - chin));
  EXPECT_NEAR(ilb, mean("brow_limbus"), 2.5f);
  EXPECT_GT(hi - lo, 5.f);
  EXPECT_LT(hi - lo, 12.f);
}


// The eyebrow's band seen from the front: per 1 mm column of x, its lower and upper border.
struct BrowColumn { float lower = 1e9f, upper = -1e9f; bool any() const { return lower < upper; } };
bool brow_part(Part p) { return p == Part::Brow; }
// Columns of 1 mm (keyed by floor(x)) of the left brow rasterised from the front: per column the
// lowest and highest point of the band (the middle 0.1 mm strip of the column).
const std::map<int, BrowColumn>& brow_columns() {
  static const std::map<int, BrowColumn> out = [] {
    std::map<int, BrowColumn> cols;
    Depth d(35.f, 20.f, 32.f, 18.f);
    d.raster(skin(), 40.f, brow_part);
    for (int i = 0; i < d.nx; ++i) {
      const float x = d.x0 + (i + 0.5f) * d.step;
      if (std::fabs(x - (std::floor(x) + 0.5f)) > 0.06f) continue;
      BrowColumn c;
      for (int j = 0; j < d.ny; ++j)
        if (d.cell(i, j) > -1e30f) {
          const float y = d.y0 + (j + 0.5f) * d.step;
          c.lower = std::min(c.lower, y);
          c.upper = std::max(c.upper, y);
        }
      if (c.any()) cols[static_cast<int>(std::floor(x))] = c;
    }
    return cols;
  }();
  return out;
}

TEST(HeadProportions, BrowsPeakLaterallyAndTheTailDoesNotDroop) {
  // Roth & Metzinger 2003 (anthropometry brow_peak): the arch's peak lies brow_peak of the eye
  // width out from the inner canthus, lateral to the lateral limbus; the head over the inner
  // canthus is the thickest part, the tail thins and ends no lower than the head (a tail below
  // the head is the sad brow).
  const auto& cols = brow_columns();
  const EyeView& e = eye();
  const float en = at("eye_l.inner").x, ex = at("eye_l.outer").x;
  auto col = [&](float x) {
    const auto it = cols.find(static_cast<int>(std::floor(x)));
    return it == cols.end() ? BrowColumn{} : it->second;
  };
  ASSERT_FALSE(cols.empty());
  // Medial end: within a few millimetres of the inner canthus.
  const float medial = static_cast<float>(cols.begin()->first);
  EXPECT_NEAR(medial, en, 5.f);
  // Peak: the highest lower border (the smoothed band: columns' mean over 3 mm).
  float peak_x = 0.f, peak_y = -1e9f;
  for (float x = en; x <= ex + 4.f; x += 1.f) {
    float y = 0.f;
    int n = 0;
    for (float d : {-1.f, 0.f, 1.f})
      if (col(x + d).any()) { y += col(x + d).lower; ++n; }
    if (n == 3 && y / n > peak_y) { peak_y = y / n; peak_x = x + 0.5f; }
  }
  const float frac = (peak_x - en) / (ex - en);
  const BrowColumn head = col(en + 1.f), tail = col(ex + 4.f);
  ASSERT_TRUE(head.any());
  ASSERT_TRUE(tail.any());
  std::printf("brow: head %.1f mm tall at x %.0f, peak %.2f of the eye width out (lateral limbus %.2f), %.1f mm over the head; tail %.1f mm tall, %+.1f mm over the head\n",
              head.upper - head.lower, en + 1.f, frac, (e.c.x + e.iris_r - en) / (ex - en), peak_y - head.lower, tail.upper - tail.lower,
              tail.lower - head.lower);
  // (the cage's columns stand 5-7 mm apart there, so the peak lands on one of them)
  EXPECT_NEAR(frac, mean("brow_peak"), 0.25f);
  EXPECT_GT(peak_x, e.c.x + e.iris_r);  // lateral to the lateral limbus
  EXPECT_LT(peak_x, ex + 1.f);          // not past the lateral canthus
  EXPECT_GT(peak_y - head.lower, 1.5f);  // an arch, not a bar
  EXPECT_LT(peak_y - head.lower, 6.f);
  EXPECT_GE(tail.lower, head.lower - 0.5f);  // the tail no lower than the head
  EXPECT_GT(head.upper - head.lower, 1.4f * (tail.upper - tail.lower));  // thick head, thin tail
}

// Cheek sections: the skin's outermost point from the head's vertical axis (x = 0, z = 5) at
// azimuth theta, per 1 mm of height from y = -110 to 0 (rays cast against the refined mesh).
std::map<int, float> cheek_section(float theta_deg) {
  const float th = theta_deg * 3.14159265f / 180.f;
  const glm::vec3 d{std::sin(th), 0.f, std::cos(th)};
  const RefinedMesh& s = skin();
  std::vector<size_t> tris;
  for (size_t t = 0; t < s.triangle_count(); ++t) {
    const glm::vec3 a = s.P[s.indices[3 * t]];
    if (a.x > 0.f && a.z > 0.f && a.y < 5.f && a.y > -115.f) tris.push_back(t);
  }
  std::map<int, float> out;
  for (int y = -110; y <= 0; ++y) {
    const glm::vec3 o{0.f, static_cast<float>(y) + 0.5f, 5.f};
    float best = -1.f;
    for (size_t t : tris) {
      const glm::vec3 a = s.P[s.indices[3 * t]], b = s.P[s.indices[3 * t + 1]], c = s.P[s.indices[3 * t + 2]];
      const glm::vec3 e1 = b - a, e2 = c - a, pv = glm::cross(d, e2);
      const float det = glm::dot(e1, pv);
      if (std::fabs(det) < 1e-9f) continue;
      const glm::vec3 tv = o - a;
      const float u = glm::dot(tv, pv) / det;
      if (u < 0.f || u > 1.f) continue;
      const glm::vec3 qv = glm::cross(tv, e1);
      const float v = glm::dot(d, qv) / det;
      if (v < 0.f || u + v > 1.f) continue;
      best = std::max(best, glm::dot(e2, qv) / det);
    }
    if (best > 0.f) out[y] = best;
  }
  return out;
}

// The throat turns forward under the chin at the cervicomental angle (in profile, the neck's front
// rises to the submental plane, which climbs gently to the chin), not along one slope from neck to
// chin. Measured on the midline profile of the refined skin: the lowest heights at which it stands
// 10 mm and 30 mm ahead of the throat. The cage's top neck row once lay 7 mm under the angle and
// the next row on the chin, and subdivision filled the angle: 9.0 mm between the two, 6.5 now
// (about 5 on the shape the cage is cast on).
TEST(HeadProportions, ThroatTurnsUnderTheChinAtTheCervicomentalAngle) {
  const RefinedMesh& s = skin();
  const float y_chin = at("chin").y;
  // The skin's midline profile in front: where its triangles' edges cross x = 0.
  std::vector<glm::vec2> profile;  // (y, z)
  for (size_t t = 0; t < s.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 a = s.P[s.indices[3 * t + k]], b = s.P[s.indices[3 * t + (k + 1) % 3]];
      if ((a.x < 0.f) == (b.x < 0.f) || a.z < 0.f) continue;
      const glm::vec3 q = a + (b - a) * (a.x / (a.x - b.x));
      if (q.y < y_chin && q.y > y_chin - 80.f) profile.push_back({q.y, q.z});
    }
  std::vector<float> throat;
  for (const glm::vec2& p : profile)
    if (p.x < y_chin - 50.f) throat.push_back(p.y);
  ASSERT_GE(throat.size(), 3u);
  std::sort(throat.begin(), throat.end());
  const float z_throat = throat[throat.size() / 2];
  auto lowest_ahead = [&](float d) {
    float y = 0.f;
    for (const glm::vec2& p : profile)
      if (p.y > z_throat + d) y = std::min(y, p.x);
    return y;
  };
  const float y10 = lowest_ahead(10.f), y30 = lowest_ahead(30.f);
  std::printf("throat z %.1f; 10 mm ahead from y %.1f, 30 mm ahead from y %.1f (chin %.1f)\n", z_throat, y10, y30, y_chin);
  EXPECT_LT(y30 - y10, 7.5f);
}

// In profile the nape rises from the neck to the occiput, the neck's muscles (trapezius,
// splenius, semispinalis) filling the space under the skull up to the nuchal lines: the back of
// the head comes no further forward between the nape and the occiput than the nape stands at
// mid-neck. Measured on sections of the refined skin at the midline and 25 mm to each side: the
// backmost skin per millimetre of height, from 50 mm under the chin up to the occiput's backmost
// point. The neck's column once faded out 22 mm over the menton behind, leaving a notch under the
// skull that the cage's rows fell into: the profile came 38 mm forward of the nape on the midline
// and 42 mm 25 mm to the side, and two control quads there were folded into bow ties of 256 mm²
// (HeadGenerator.NeckIsNotFoldedAtRest). Now 2.0 and 2.4 mm, just above the nape: the neck's
// gentle lordosis.
TEST(HeadProportions, NapeRisesToTheOcciputWithoutANotch) {
  const RefinedMesh& s = skin();
  const float y_chin = at("chin").y;
  for (float x0 : {0.f, 25.f, -25.f}) {
    std::map<int, float> back;  // height (mm, floor) -> the backmost z
    for (size_t t = 0; t < s.triangle_count(); ++t)
      for (int k = 0; k < 3; ++k) {
        const glm::vec3 a = s.P[s.indices[3 * t + k]], b = s.P[s.indices[3 * t + (k + 1) % 3]];
        if ((a.x < x0) == (b.x < x0) || a.z > -20.f) continue;
        const glm::vec3 q = a + (b - a) * ((x0 - a.x) / (b.x - a.x));
        const int y = static_cast<int>(std::floor(q.y));
        if (auto it = back.find(y); it == back.end() || q.z < it->second) back[y] = q.z;
      }
    const auto nape = back.lower_bound(static_cast<int>(y_chin) - 50);  // (the rows are a few mm apart)
    ASSERT_NE(nape, back.end()) << x0;
    const int y_nape = nape->first;
    int y_occ = y_nape;
    for (const auto& [y, z] : back)
      if (y > y_nape && y < 60 && z < back[y_occ]) y_occ = y;
    float forward = 0.f;
    int y_fwd = y_nape;
    for (const auto& [y, z] : back)
      if (y > y_nape && y < y_occ && z - back[y_nape] > forward) forward = z - back[y_nape], y_fwd = y;
    std::printf("x %+.0f: nape z %.1f at y %d, occiput z %.1f at y %d; the profile comes %.1f mm forward of the nape at y %d\n", x0,
                back[y_nape], y_nape, back[y_occ], y_occ, forward, y_fwd);
    EXPECT_LT(back[y_occ], back[y_nape] - 8.f) << x0;  // the occiput stands out behind the nape
    EXPECT_LT(forward, 3.f) << x0;
  }
}

TEST(HeadProportions, CheeksAreFullBetweenTheCheekboneAndTheJawLine) {
  // A young adult's malar and buccal soft tissue is convex from the zygoma down to the jaw line,
  // with no hollow or step at rest. In vertical sections through the cheek, the skin between the
  // cheekbone's prominence and the lower cheek beside the chin (15 mm below the mouth corner)
  // nowhere lies behind the straight line joining them.
  const float y_low = at("mouth.corner_l").y - 15.f;
  for (float theta : {40.f, 46.f, 52.f, 58.f}) {
    const auto sec = cheek_section(theta);
    int yz = 0;
    float rz = -1e9f;
    for (auto [y, r] : sec)
      if (y > -30 && y < -10 && r > rz) { rz = r; yz = y; }
    ASSERT_FALSE(sec.empty()) << theta;
    const auto lo = sec.lower_bound(std::max(static_cast<int>(std::floor(y_low)), sec.begin()->first + 8));
    ASSERT_NE(lo, sec.end()) << theta;
    float worst = -1e9f;
    int at_y = 0, n = 0;
    for (auto [y, r] : sec) {
      if (y >= yz || y <= lo->first) continue;
      const float chord = rz + (lo->second - rz) * static_cast<float>(y - yz) / static_cast<float>(lo->first - yz);
      ++n;
      if (chord - r > worst) { worst = chord - r; at_y = y; }
    }
    std::printf("cheek at %.0f deg: zygoma y %d, lower cheek y %d, deepest %.2f mm behind the chord at y %d\n", theta, yz, lo->first, worst, at_y);
    EXPECT_GT(n, 20) << theta;
    EXPECT_LT(worst, 0.3f) << "at " << theta << " deg, y " << at_y;
  }
}


// --- Cranium, thirds, ears, rest surface ----------------------------------------------------

// Lowest midline point of the soft-tissue chin (the "chin" landmark is the pogonion, the most
// forward one).
float menton_y() {
  float y = at("chin").y;
  for (const auto& p : skin().P)
    if (std::fabs(p.x) < 1.f && p.z > at("chin").z - 14.f && p.y < at("chin").y + 5.f) y = std::min(y, p.y);
  return y;
}

// Midline profile points (|x| < 0.8 mm, the face's front half).
std::vector<glm::vec3> midline_profile() {
  std::vector<glm::vec3> out;
  for (const auto& p : skin().P)
    if (std::fabs(p.x) < 1.2f && p.z > 40.f) out.push_back(p);
  return out;
}

struct Landmarks {
  float vertex, menton, trichion, glabella_y, glabella_z, subnasale, subnasale_z, pronasale_z, opisthocranion_z, eu_half;
  float ear_top, ear_bottom, ear_front, ear_back, ear_length, ear_width, ear_tilt_deg;
};

const Landmarks& measured() {
  static const Landmarks L = [] {
    Landmarks l{};
    const RefinedMesh& s = skin();
    l.vertex = -1e9f;
    for (const auto& p : s.P) l.vertex = std::max(l.vertex, p.y);
    l.menton = menton_y();
    // Trichion: the lowest midline point of the scalp in front.
    l.trichion = 1e9f;
    for (size_t t = 0; t < s.triangle_count(); ++t) {
      if (s.tri_parts[t] != Part::Scalp) continue;
      for (int k = 0; k < 3; ++k) {
        const glm::vec3 p = s.P[s.indices[3 * t + k]];
        if (std::fabs(p.x) < 2.f && p.z > 40.f) l.trichion = std::min(l.trichion, p.y);
      }
    }
    // Glabella: the most forward midline point between the nasion and 25 mm above it.
    const auto prof = midline_profile();
    l.glabella_z = -1e9f;
    for (const auto& p : prof)
      if (p.y > at("nose.root").y && p.y < at("nose.root").y + 25.f && p.z > l.glabella_z) { l.glabella_z = p.z; l.glabella_y = p.y; }
    // Subnasale: on the profile (the most forward midline skin per 0.5 mm of height), the
    // deepest point behind the chord from the nose tip (pronasale) to the upper lip (labrale
    // superius, the most forward point of the upper lip).
    std::map<int, float> front;
    for (const auto& p : prof) {
      auto [it, fresh] = front.try_emplace(static_cast<int>(std::floor(p.y * 2.f)), p.z);
      if (!fresh) it->second = std::max(it->second, p.z);
    }
    const glm::vec3 prn = at("nose.tip");
    glm::vec2 ls{0.f, -1e9f};
    for (auto [k, z] : front)
      if (0.5f * k < at("lip.upper_mid").y + 12.f && 0.5f * k > at("lip.upper_mid").y && z > ls.y) ls = {0.5f * k, z};
    float deepest = -1e9f;
    const glm::vec2 a{prn.y, prn.z};
    glm::vec2 n = glm::normalize(glm::vec2(-(ls - a).y, (ls - a).x));
    if (n.y > 0.f) n = -n;  // pointing back, into the face
    for (auto [k, z] : front) {
      const float y = 0.5f * k;
      // (z > ls - 10: bands where only the mouth's inner lining is that close to the midline)
      if (y >= prn.y || y <= ls.x || z < ls.y - 10.f) continue;
      const float d = glm::dot(glm::vec2(y, z) - a, n);
      if (d > deepest) { deepest = d; l.subnasale = y; l.subnasale_z = z; }
    }
    l.pronasale_z = -1e9f;
    for (const auto& p : prof)
      if (p.y > l.subnasale && p.y < at("nose.root").y) l.pronasale_z = std::max(l.pronasale_z, p.z);
    // Head length: glabella to the most backward midline point (opisthocranion).
    l.opisthocranion_z = 1e9f;
    for (const auto& p : s.P)
      if (std::fabs(p.x) < 2.f && p.y > l.glabella_y - 40.f) l.opisthocranion_z = std::min(l.opisthocranion_z, p.z);
    // Ears: the auricle (the rigid part ear_l, refined like the skin), measured along its own
    // long axis (the principal axis of its points seen from the side) and across it, as the
    // morphological ear length (superaurale-subaurale) and width are.
    {
      const RefinedMesh e = refine(part("ear_l"));
      glm::vec2 mean_yz(0.f);
      for (const auto& p : e.P) mean_yz += glm::vec2(p.y, p.z);
      mean_yz /= static_cast<float>(e.P.size());
      float syy = 0.f, syz = 0.f, szz = 0.f;
      for (const auto& p : e.P) {
        const glm::vec2 d = glm::vec2(p.y, p.z) - mean_yz;
        syy += d.x * d.x, syz += d.x * d.y, szz += d.y * d.y;
      }
      const float angle = 0.5f * std::atan2(2.f * syz, syy - szz);  // of the long axis from +y toward +z
      const glm::vec2 along{std::cos(angle), std::sin(angle)}, across{-along.y, along.x};
      float a0 = 1e9f, a1 = -1e9f, c0 = 1e9f, c1 = -1e9f;
      l.ear_top = -1e9f, l.ear_bottom = 1e9f, l.ear_front = -1e9f, l.ear_back = 1e9f;
      for (const auto& p : e.P) {
        const glm::vec2 d = glm::vec2(p.y, p.z) - mean_yz;
        a0 = std::min(a0, glm::dot(d, along)), a1 = std::max(a1, glm::dot(d, along));
        c0 = std::min(c0, glm::dot(d, across)), c1 = std::max(c1, glm::dot(d, across));
        l.ear_top = std::max(l.ear_top, p.y), l.ear_bottom = std::min(l.ear_bottom, p.y);
        l.ear_front = std::max(l.ear_front, p.z), l.ear_back = std::min(l.ear_back, p.z);
      }
      l.ear_length = a1 - a0, l.ear_width = c1 - c0;
      l.ear_tilt_deg = -angle * 180.f / 3.14159265f;
    }
    // Head breadth (eu-eu): the widest the cranium gets above the ears.
    l.eu_half = 0.f;
    for (const auto& p : s.P)
      if (p.y > l.ear_top + 2.f) l.eu_half = std::max(l.eu_half, std::fabs(p.x));
    std::printf("head: vertex-menton %.1f, glabella-opisthocranion %.1f, eu-eu %.1f mm; thirds tr-g %.1f, g-sn %.1f, sn-me %.1f mm\n",
                l.vertex - l.menton, l.glabella_z - l.opisthocranion_z, 2 * l.eu_half, l.trichion - l.glabella_y,
                l.glabella_y - l.subnasale, l.subnasale - l.menton);
    std::printf("ear: length %.1f, width %.1f mm, leaning back %.0f deg, top %.1f mm from the brow line, bottom %.1f mm from the subnasale, front %.1f mm behind the outer canthus\n",
                l.ear_length, l.ear_width, l.ear_tilt_deg, l.ear_top - at("brow_l.mid").y, l.ear_bottom - l.subnasale,
                at("eye_l.outer").z - l.ear_front);
    return l;
  }();
  return L;
}

TEST(HeadProportions, CraniumHeightLengthAndBreadth) {
  const Landmarks& l = measured();
  EXPECT_NEAR(l.vertex - l.menton, mean("head_height"), 0.04f * mean("head_height"));
  EXPECT_NEAR(l.glabella_z - l.opisthocranion_z, mean("head_length"), 0.04f * mean("head_length"));
  EXPECT_NEAR(2 * l.eu_half, mean("head_breadth"), 0.04f * mean("head_breadth"));
}

TEST(HeadProportions, FacialThirds) {
  const Landmarks& l = measured();
  const float upper = l.trichion - l.glabella_y, middle = l.glabella_y - l.subnasale, lower = l.subnasale - l.menton;
  EXPECT_NEAR(upper, mean("trichion_glabella"), 0.08f * mean("trichion_glabella"));
  EXPECT_NEAR(middle, mean("glabella_subnasale"), 0.08f * mean("glabella_subnasale"));
  EXPECT_NEAR(lower, mean("subnasale_menton"), 0.06f * mean("subnasale_menton"));
  // Each third's share of trichion-menton as in the table (the sampled adults' lower third is
  // the longest, 37 %, not the canon's equal thirds).
  const float total = upper + middle + lower;
  const float want_total = mean("trichion_glabella") + mean("glabella_subnasale") + mean("subnasale_menton");
  EXPECT_NEAR(upper / total, mean("trichion_glabella") / want_total, 0.03f);
  EXPECT_NEAR(middle / total, mean("glabella_subnasale") / want_total, 0.03f);
  EXPECT_NEAR(lower / total, mean("subnasale_menton") / want_total, 0.03f);
}

TEST(HeadProportions, EarsBetweenBrowAndNoseBaseOfAdultSize) {
  const Landmarks& l = measured();
  EXPECT_NEAR(l.ear_length, mean("ear_length"), 0.08f * mean("ear_length"));
  EXPECT_NEAR(l.ear_width, mean("ear_width"), 0.12f * mean("ear_width"));
  // The long axis leans back, 10-20 degrees from vertical in adults.
  EXPECT_GT(l.ear_tilt_deg, 8.f);
  EXPECT_LT(l.ear_tilt_deg, 22.f);
  // Top near the brow line, lobe near the level of the nose base (the classical placement,
  // which the measured heads follow within a few millimetres).
  EXPECT_NEAR(l.ear_top, at("brow_l.mid").y, 8.f);
  EXPECT_NEAR(l.ear_bottom, l.subnasale, 8.f);
}

TEST(HeadProportions, EarStandsOffTheHeadWithItsHelixScaphaAndAntihelix) {
  // The auricle stands off the side of the head (ANSUR II ear protrusion, the helix's farthest
  // point from the head: 23.2 male / 20.4 female mean), with a groove behind it, and its lateral
  // face carries the relief: across its upper third, from the back, the helix's rim, the scapha
  // (a groove) and the antihelix (a ridge).
  const RefinedMesh e = refine(part("ear_l"));
  // The side of the head: the skin's largest x per 2 mm cell of (y, z).
  std::map<std::pair<int, int>, float> side;
  auto key = [](const glm::vec3& p) { return std::make_pair(int(std::floor(p.y / 2.f)), int(std::floor(p.z / 2.f))); };
  for (const auto& p : skin().P)
    if (p.x > 0.f) {
      auto [it, fresh] = side.try_emplace(key(p), p.x);
      if (!fresh) it->second = std::max(it->second, p.x);
    }
  float protrusion = 0.f, behind = 0.f;
  for (size_t i = 0; i < e.P.size(); ++i) {
    const auto it = side.find(key(e.P[i]));
    if (it == side.end()) continue;
    const float off = e.P[i].x - it->second;
    protrusion = std::max(protrusion, off);
    if (e.N[i].x < -0.5f) behind = std::max(behind, off);  // the medial face, turned to the head
  }
  std::printf("ear: protrusion %.1f mm, its medial face up to %.1f mm off the head\n", protrusion, behind);
  EXPECT_NEAR(protrusion, 21.8f, 4.f);
  EXPECT_GT(behind, 10.f);  // the cephaloauricular groove
  // Lateral profile across the upper third: the highest lateral point per 1 mm of z.
  float y0 = 1e9f, y1 = -1e9f;
  for (const auto& p : e.P) y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  const float yb = y1 - 0.3f * (y1 - y0);
  std::map<int, float> lateral;
  for (size_t i = 0; i < e.P.size(); ++i)
    if (e.N[i].x > 0.2f && std::fabs(e.P[i].y - yb) < 1.5f) {
      float& h = lateral.try_emplace(int(std::floor(e.P[i].z)), -1e9f).first->second;
      h = std::max(h, e.P[i].x);
    }
  std::vector<float> h;
  for (const auto& [z, x] : lateral) h.push_back(x);  // from the back (lowest z) forward
  ASSERT_GT(h.size(), 10u);
  // The rim: the first local maximum from the back; then the scapha's minimum; then the
  // antihelix's maximum.
  size_t k = 1;
  while (k + 1 < h.size() && !(h[k] >= h[k - 1] && h[k] >= h[k + 1])) ++k;
  const float rim = h[k];
  while (k + 1 < h.size() && h[k + 1] <= h[k]) ++k;
  const float scapha = h[k];
  while (k + 1 < h.size() && h[k + 1] >= h[k]) ++k;
  const float antihelix = h[k];
  std::printf("ear relief across its upper third: rim %.1f, scapha %.1f, antihelix %.1f mm (x)\n", rim, scapha, antihelix);
  EXPECT_GT(rim - scapha, 1.5f);
  EXPECT_GT(antihelix - scapha, 1.5f);
}

TEST(HeadProportions, RestSurfaceHasNoDentsOrGroovesOutsideTheFeatures) {
  // A young neutral face has no folds, dents or grooves at rest. On the plain skin of the face
  // and forehead (outside the orbits, the nose, the mouth and nasolabial region, the ears and
  // below the jaw line), no point may lie more than 0.45 mm behind the mean of the skin within
  // 6 mm of it (along its normal): a groove 1 mm deep and 3 mm wide reads about 0.7 mm here, the
  // face's broad concavities (temples, the brow-forehead turn) 0.1-0.3 mm.
  const RefinedMesh& s = skin();
  const float R = 6.f;
  std::map<std::tuple<int, int, int>, std::vector<int>> grid;
  auto cell = [&](const glm::vec3& p) { return std::make_tuple(int(std::floor(p.x / R)), int(std::floor(p.y / R)), int(std::floor(p.z / R))); };
  for (int i = 0; i < static_cast<int>(s.P.size()); ++i) grid[cell(s.P[i])].push_back(i);
  std::vector<char> plain(s.P.size(), 0);
  for (size_t t = 0; t < s.triangle_count(); ++t)
    if (s.tri_parts[t] == Part::Skin || s.tri_parts[t] == Part::Scalp || s.tri_parts[t] == Part::Brow)
      for (int k = 0; k < 3; ++k) plain[s.indices[3 * t + k]] = 1;
  const glm::vec3 ec = head().eye_center_l;
  float worst = 0.f;
  glm::vec3 where(0.f);
  int judged = 0;
  for (int i = 0; i < static_cast<int>(s.P.size()); ++i) {
    const glm::vec3 p = s.P[i];
    const float ax = std::fabs(p.x);
    if (!plain[i] || p.z < 20.f) continue;
    if (std::hypot(ax - ec.x, p.y - ec.y) < 22.f) continue;  // orbit, lids, lid crease
    if (ax < at("nose.wing_l").x + 6.f && p.y < at("nose.root").y + 2.f && p.y > at("nose.wing_l").y - 8.f) continue;
    if (ax < at("mouth.corner_l").x + 12.f && p.y < at("nose.wing_l").y && p.y > at("chin").y - 30.f) continue;
    if (p.y < at("jaw.angle_l").y + 5.f) continue;  // the jaw's turn into the neck
    const auto [cx, cy, cz] = cell(p);
    glm::vec3 c(0.f);
    int n = 0;
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b)
        for (int d = -1; d <= 1; ++d) {
          const auto it = grid.find({cx + a, cy + b, cz + d});
          if (it == grid.end()) continue;
          for (int j : it->second)
            if (glm::length(s.P[j] - p) < R) { c += s.P[j]; ++n; }
        }
    const float depth = glm::dot(s.N[i], c / static_cast<float>(n) - p);
    ++judged;
    if (depth > worst) { worst = depth; where = p; }
  }
  std::printf("rest surface: deepest dent %.2f mm at (%.1f, %.1f, %.1f) over %d points\n", worst, where.x, where.y, where.z, judged);
  EXPECT_GT(judged, 5000);
  EXPECT_LT(worst, 0.45f) << "at " << where.x << ", " << where.y << ", " << where.z;
}

// The nose base seen from below (orthographic, looking up +y): per 0.1 mm cell of (x, z), the
// lowest skin above the upper lip and the part it belongs to. The nostril openings are the cells
// where the dark lining of the vestibule shows.
struct NostrilView {
  float centre_x = 0, centre_z = 0;  // of the left opening
  float axis_deg = 0;                // its long axis off the midline (+: the front end medial)
  float length = 0, width = 0;       // along / across that axis
  float front_width = 0, back_width = 0;  // across it in the front and back thirds
  float medial_x = 0, lateral_x = 0;  // the opening's x range at its widest
  float columella = 0;               // skin between the two openings at their middle
  int cells = 0, cells_r = 0;
};

const NostrilView& nostrils() {
  static const NostrilView v = [] {
    const RefinedMesh& s = skin();
    const float step = 0.1f, x0 = -25.f, z0 = 85.f;
    const int nx = 500, nz = 400;
    // (the skin over 5 mm below the subnasale: lower down, the upper lip's vermilion border, the
    // most forward part of the lip, would hide the nostrils' back)
    const float y_cut = measured().subnasale - 5.f;
    std::vector<float> low(static_cast<size_t>(nx * nz), 1e9f);
    std::vector<Part> part(low.size(), Part::Skin);
    for (size_t t = 0; t < s.triangle_count(); ++t) {
      const glm::vec3 a = s.P[s.indices[3 * t]], b = s.P[s.indices[3 * t + 1]], c = s.P[s.indices[3 * t + 2]];
      if (std::min({a.y, b.y, c.y}) < y_cut || std::min({a.z, b.z, c.z}) < z0) continue;
      const int i0 = std::max(0, static_cast<int>((std::min({a.x, b.x, c.x}) - x0) / step));
      const int i1 = std::min(nx - 1, static_cast<int>((std::max({a.x, b.x, c.x}) - x0) / step) + 1);
      const int j0 = std::max(0, static_cast<int>((std::min({a.z, b.z, c.z}) - z0) / step));
      const int j1 = std::min(nz - 1, static_cast<int>((std::max({a.z, b.z, c.z}) - z0) / step) + 1);
      const float det = (b.z - c.z) * (a.x - c.x) + (c.x - b.x) * (a.z - c.z);
      if (std::fabs(det) < 1e-12f) continue;
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) {
          const float x = x0 + (i + 0.5f) * step, z = z0 + (j + 0.5f) * step;
          const float l0 = ((b.z - c.z) * (x - c.x) + (c.x - b.x) * (z - c.z)) / det;
          const float l1 = ((c.z - a.z) * (x - c.x) + (a.x - c.x) * (z - c.z)) / det;
          const float l2 = 1.f - l0 - l1;
          if (l0 < -1e-4f || l1 < -1e-4f || l2 < -1e-4f) continue;
          const float y = l0 * a.y + l1 * b.y + l2 * c.y;
          const size_t id = static_cast<size_t>(j * nx + i);
          if (y < low[id]) { low[id] = y; part[id] = s.tri_parts[t]; }
        }
    }
    NostrilView n;
    std::vector<glm::vec2> left, right;
    for (int j = 0; j < nz; ++j)
      for (int i = 0; i < nx; ++i)
        if (part[static_cast<size_t>(j * nx + i)] == Part::MouthCavity && low[static_cast<size_t>(j * nx + i)] < 1e8f)
          (x0 + (i + 0.5f) * step > 0.f ? left : right).push_back({x0 + (i + 0.5f) * step, z0 + (j + 0.5f) * step});
    n.cells = static_cast<int>(left.size());
    n.cells_r = static_cast<int>(right.size());
    if (left.size() < 100) return n;
    glm::vec2 c(0.f);
    for (const auto& p : left) c += p / static_cast<float>(left.size());
    float sxx = 0, sxz = 0, szz = 0;
    for (const auto& p : left) {
      const glm::vec2 d = p - c;
      sxx += d.x * d.x, sxz += d.x * d.y, szz += d.y * d.y;
    }
    const float ang = 0.5f * std::atan2(2.f * sxz, sxx - szz);  // major axis angle from +x
    glm::vec2 ax{std::cos(ang), std::sin(ang)};
    if (ax.y < 0.f) ax = -ax;  // pointing forward
    const glm::vec2 ac{-ax.y, ax.x};
    float a0 = 1e9f, a1 = -1e9f, b0 = 1e9f, b1 = -1e9f;
    for (const auto& p : left) {
      a0 = std::min(a0, glm::dot(p - c, ax)), a1 = std::max(a1, glm::dot(p - c, ax));
      b0 = std::min(b0, glm::dot(p - c, ac)), b1 = std::max(b1, glm::dot(p - c, ac));
    }
    n.centre_x = c.x, n.centre_z = c.y;
    n.axis_deg = std::atan2(-ax.x, ax.y) / kDeg;
    n.length = a1 - a0, n.width = b1 - b0;
    // Widths across the axis in the front and back thirds of the length.
    float f0 = 1e9f, f1 = -1e9f, k0 = 1e9f, k1 = -1e9f;
    for (const auto& p : left) {
      const float a = glm::dot(p - c, ax), b = glm::dot(p - c, ac);
      if (a > a1 - (a1 - a0) / 3.f) f0 = std::min(f0, b), f1 = std::max(f1, b);
      if (a < a0 + (a1 - a0) / 3.f) k0 = std::min(k0, b), k1 = std::max(k1, b);
    }
    n.front_width = f1 - f0, n.back_width = k1 - k0;
    // The columella and the alar wall at the openings' middle (1 mm band of z).
    float lmin = 1e9f, lmax = -1e9f, rmax = -1e9f;
    for (const auto& p : left)
      if (std::fabs(p.y - c.y) < 0.5f) lmin = std::min(lmin, p.x), lmax = std::max(lmax, p.x);
    for (const auto& p : right)
      if (std::fabs(p.y - c.y) < 0.5f) rmax = std::max(rmax, p.x);
    n.medial_x = lmin, n.lateral_x = lmax;
    n.columella = lmin - rmax;
    std::printf("nostrils from below: %d / %d cells; left opening at (%.1f, %.1f), %.1f x %.1f mm (ratio %.2f), axis %.0f deg off the midline, "
                "front third %.1f / back third %.1f wide, x %.1f..%.1f; columella %.1f mm\n",
                n.cells, n.cells_r, c.x, c.y, n.length, n.width, n.length / n.width, n.axis_deg, n.front_width, n.back_width, lmin, lmax, n.columella);
    return n;
  }();
  return v;
}

// The alar-facial groove round the ala's base: on the skin lateral of the nostril (the ala's face
// and the cheek and lip beside it, from the subnasale's level up 9 mm), the points lying deepest behind the mean of the skin within
// 4 mm (along the normal). Its depth is the deepest; the ala's outer edge (alare) is the most
// lateral point of the groove (where it reads at least 60 % of that depth).
struct AlarGroove { float x = 0, depth = 0; };
const AlarGroove& alar_groove() {
  static const AlarGroove g = [] {
    const RefinedMesh& s = skin();
    const float x0 = nostrils().lateral_x + 2.f, y0 = measured().subnasale;
    const float R = 4.f;
    std::vector<std::pair<float, float>> dents;  // (x, depth)
    for (size_t i = 0; i < s.P.size(); ++i) {
      const glm::vec3 p = s.P[i];
      if (p.x < x0 || p.x > x0 + 9.f || p.y < y0 - 1.f || p.y > y0 + 9.f || p.z < 80.f || s.N[i].y < -0.5f || s.N[i].x < 0.1f) continue;
      glm::vec3 c(0.f);
      int n = 0;
      for (const auto& q : s.P)
        if (std::fabs(q.x - p.x) < R && std::fabs(q.y - p.y) < R && std::fabs(q.z - p.z) < R && glm::length(q - p) < R) c += q, ++n;
      dents.push_back({p.x, glm::dot(s.N[i], c / static_cast<float>(n) - p)});
    }
    AlarGroove a;
    for (auto [x, d] : dents) a.depth = std::max(a.depth, d);
    for (auto [x, d] : dents)
      if (d >= 0.6f * a.depth) a.x = std::max(a.x, x);
    std::printf("alar-facial groove: %.2f mm deep, out to x %.1f (nose width %.1f)\n", a.depth, a.x, 2 * a.x);
    return a;
  }();
  return g;
}

// The ala in a horizontal section of the skin, the left side: the outermost x per 0.5 mm of
// depth, from the tip back, lateral of the nostril. The ala's outline seen from the front is its
// widest point (alare, al); behind it the section turns back in to the alar-facial groove (the
// alar curvature point, ac) before the cheek runs out again. A flat wing blended into the cheek
// has no turn: its flare (al - ac) is 0.
struct AlaSection { float y = 0, al = 0, ac = 0, z_al = 0, z_ac = 0; };
AlaSection ala_section_at(float y0) {
  const RefinedMesh& s = skin();
  const float z_sn = measured().subnasale_z, x_min = nostrils().lateral_x;  // lateral of the opening, in front of the cheek
  std::map<int, float> outer;  // z bin (0.5 mm) -> the largest x
  for (size_t t = 0; t < s.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int ia = s.indices[3 * t + k], ib = s.indices[3 * t + (k + 1) % 3];
      const glm::vec3 p = s.P[ia], q = s.P[ib];
      if ((p.y - y0) * (q.y - y0) > 0.f || p.y == q.y) continue;
      if (s.N[ia].x + s.N[ib].x < 0.f) continue;  // the outside of the nose, not the vestibule's wall
      const glm::vec3 c = p + (q - p) * ((y0 - p.y) / (q.y - p.y));  // the edge crossing the section
      if (c.x < x_min || c.x > 35.f || c.z < z_sn - 5.f) continue;
      float& x = outer.try_emplace(static_cast<int>(std::floor(c.z / 0.5f)), -1e9f).first->second;
      x = std::max(x, c.x);
    }
  std::vector<std::pair<float, float>> curve;  // (z, x) from the tip back
  for (auto it = outer.rbegin(); it != outer.rend(); ++it) curve.push_back({0.5f * it->first + 0.25f, it->second});
  AlaSection r;
  r.y = y0;
  if (curve.empty()) return r;
  size_t k = 0;
  while (k + 1 < curve.size() && curve[k + 1].second >= curve[k].second - 0.05f) ++k;  // out to alare
  r.al = curve[k].second, r.z_al = curve[k].first;
  while (k + 1 < curve.size() && curve[k + 1].second <= curve[k].second + 0.05f && curve[k + 1].first > r.z_al - 6.f) ++k;  // in to the groove
  r.ac = curve[k].second, r.z_ac = curve[k].first;
  return r;
}
// The ala's own rows: climbing from the subnasale per 0.5 mm, the first section that turns in
// behind the ala is its lowest; the ala goes on up while each section's widest point stays in
// front of the groove of the section below (higher, the outline's widest point is the cheek
// behind the groove). Of those sections, the one where the ala is widest. (Not a fixed band over
// the measured subnasale: that is the profile's deepest point between the tip and the upper
// lip, and moves with the lip's shape, not the ala's.)
const AlaSection& ala_section() {
  static const AlaSection a = [] {
    AlaSection best, below;
    bool in_ala = false;
    float lowest = 0.f;
    for (float h = 0.f; h <= 16.f; h += 0.5f) {
      const AlaSection r = ala_section_at(measured().subnasale + h);
      const bool turns = r.z_al > r.z_ac;
      if (in_ala && (!turns || r.z_al <= below.z_ac)) break;  // past the ala's top
      if (!turns) continue;  // below the ala
      if (!in_ala) lowest = r.y, in_ala = true;
      if (r.al > best.al) best = r;
      below = r;
    }
    std::printf("ala %.1f mm above the subnasale (its lowest section %.1f): alare x %.1f (z %.1f), the groove behind it x %.1f (z %.1f): flare %.2f mm\n",
                best.y - measured().subnasale, lowest - measured().subnasale, best.al, best.z_al, best.ac, best.z_ac, best.al - best.ac);
    return best;
  }();
  return a;
}

TEST(HeadProportions, NostrilsFromBelowAreTeardropsPointingAtTheTip) {
  // Two openings, one each side of the columella; each an oval a little longer than wide whose
  // long axis leans off the midline toward the tip (the axes of the two nostrils meet at
  // 71-100 degrees in most adults: Bae et al. 2009) and which narrows toward the tip.
  const NostrilView& n = nostrils();
  ASSERT_GT(n.cells, 1500);  // 15 mm^2 and more
  EXPECT_NEAR(n.cells, n.cells_r, 0.05f * n.cells);
  const HeadLayout L = head_layout(mean_measures(table(), 0.5f), {}, load_sculpt(data_file("head/sculpt.tsv")));
  EXPECT_NEAR(n.axis_deg, L.sculpt.nostril_axis, 15.f);
  EXPECT_GT(n.length / n.width, 1.1f);
  EXPECT_LT(n.length / n.width, 2.2f);
  EXPECT_LT(n.front_width, 0.9f * n.back_width);  // the teardrop's point toward the tip
  EXPECT_LT(n.centre_z, at("nose.tip").z - 3.f);
  EXPECT_GT(n.centre_z, measured().subnasale_z);
}

TEST(HeadProportions, ColumellaAndAlarWallAsMeasured) {
  const NostrilView& n = nostrils();
  ASSERT_GT(n.cells, 100);
  EXPECT_NEAR(n.columella, mean("columella_width"), 1.5f);
  // The alar wall from alare to the opening: [B]'s half columella, the opening across and the
  // wall (3.6 + 8.8 + 4.85 mm here) fall 0.9 mm short of [K]'s half al-al (18.1), which
  // NoseWidthTipProtrusionAndTheAlarCrease holds to 3 %; so the wall comes out that much thicker.
  EXPECT_NEAR(ala_section().al - n.lateral_x, mean("alar_thickness"), 1.5f);
}

TEST(HeadProportions, NoseWidthTipProtrusionAndTheAlarCrease) {
  // Nose width (al-al) between the alae's widest points; the tip in front of the subnasale
  // (sn-prn); and the alar-facial groove a visible crease round the ala's base, unlike the plain
  // skin elsewhere (RestSurfaceHasNoDentsOrGroovesOutsideTheFeatures allows 0.45 mm at 6 mm).
  std::printf("nose width (al-al) %.1f mm\n", 2.f * ala_section().al);
  EXPECT_NEAR(2.f * ala_section().al, mean("nose_width"), 0.03f * mean("nose_width"));
  const AlarGroove& g = alar_groove();
  EXPECT_GT(g.depth, 0.3f);
  const Landmarks& l = measured();
  std::printf("tip protrusion (sn-prn) %.1f mm\n", l.pronasale_z - l.subnasale_z);
  EXPECT_NEAR(l.pronasale_z - l.subnasale_z, mean("tip_protrusion"), 2.f);
}

TEST(HeadProportions, AlaIsARoundedWingBulgingBeyondItsGroove) {
  // Seen from the front the ala bulges out beyond the alar-facial groove behind it (al-al over
  // ac-ac: 0.42 mm when the ala was a flat lens blended into the cheek).
  const AlaSection& a = ala_section();
  // [K]'s flare is 0.95 mm for men and 3.6 mm for women: the wing of the sex-0.5 head stands out
  // between the two (a little less than their mean since the sidewalls widen down to it).
  EXPECT_GT(a.z_al, a.z_ac);
  EXPECT_GT(a.al - a.ac, table().mixed("alar_flare", 1.f));
  EXPECT_LT(a.al - a.ac, 5.f);
}

// --- Lips ------------------------------------------------------------------------------------

// The closed mouth at rest seen from the front (orthographic, the skin's front-most surface and
// its part per 0.1 mm cell) and in the midline profile, with the landmarks of lip anthropometry:
// stomion (sto, the lip line), labiale superius / inferius (ls / li, the vermilion border at the
// midline), the crista philtri (cph, the bow's peaks), the cheilion (ch, the corner), the
// subnasale (sn) and the soft-tissue pogonion (pg).
struct LipView {
  float sto = 0, ls = 0, li = 0;       // y on the midline
  float bow_peak_x = 0, bow_rise = 0;  // the upper border's highest point beside the midline, over ls
  float ch_x = 0, ch_y = 0;            // the left corner (the red's farthest x)
  float philtrum_crest_x = 0, philtrum_groove = 0, philtrum_groove_high = 0;  // columns' crests; groove depth low / high
  float philtrum_length = 0;           // sn-ls, straight
  float upper_protrusion = 0, lower_protrusion = 0;  // most prominent lip points ahead of Sn-Pg'
  float sulcus = 0;                    // mentolabial sulcus behind Li-Pg'
  float setback_upper = 0, setback_lower = 0;  // the border behind the red's most forward point, in profile
  float white_roll = 0, white_roll_philtrum = 0;  // ridge at the border over a 3 mm chord; the same on the philtrum
  float corner_tuck = 0;               // the corner behind the chord of the section through it (8 mm)
};

bool is_lip(Part p) { return p == Part::Lips; }

const LipView& lips() {
  static const LipView v = [] {
    LipView l;
    const float y_c = at("lip.upper_mid").y;
    Depth d(0.f, y_c, 36.f, 34.f);
    d.raster(skin(), 40.f);
    auto z = [&](float x, float y) { return d.get(x, y); };
    // The lip line on the midline: the deepest point of the profile between the lips' fronts
    // (within 1.5 mm of the cage's lip line).
    const float y_line0 = 0.5f * (at("lip.upper_mid").y + at("lip.lower_mid").y);
    // (within 1.5 mm of the cage's lip line), or the middle of the gap if the lips are apart.
    float zmin = 1e9f, gap0 = 1e9f, gap1 = -1e9f;
    for (float y = y_line0 - 2.5f; y <= y_line0 + 2.5f; y += 0.1f) {
      if (z(0.f, y) < zmin) { zmin = z(0.f, y); l.sto = y; }
      if (z(0.f, y) < -1e8f) gap0 = std::min(gap0, y), gap1 = std::max(gap1, y);
    }
    if (gap1 >= gap0) l.sto = 0.5f * (gap0 + gap1);
    // The red's top and bottom on each column, grown from the lip line.
    auto top = [&](float x, float y0) {
      float y = y0;
      while (!is_lip(d.part_at(x, y)) && y < y0 + 2.5f) y += 0.1f;  // over the gap
      while (is_lip(d.part_at(x, y + 0.1f)) && y < y0 + 20.f) y += 0.1f;
      return y;
    };
    auto bottom = [&](float x, float y0) {
      float y = y0;
      while (!is_lip(d.part_at(x, y)) && y > y0 - 2.5f) y -= 0.1f;
      while (is_lip(d.part_at(x, y - 0.1f)) && y > y0 - 20.f) y -= 0.1f;
      return y;
    };
    l.ls = top(0.f, l.sto);
    l.li = bottom(0.f, l.sto);
    float y_line = l.sto;  // the lip line, followed outward: the gap between the reds, or where they meet
    for (float x = 0.05f; x < 34.f; x += 0.1f) {
      if (is_lip(d.part_at(x, y_line))) {
        float zm = 1e9f, ym = y_line;
        for (float y = y_line - 1.5f; y <= y_line + 1.5f; y += 0.1f)
          if (is_lip(d.part_at(x, y)) && z(x, y) < zm) zm = z(x, y), ym = y;
        y_line = ym;
      } else {
        float ya = y_line, yb = y_line;
        while (!is_lip(d.part_at(x, ya)) && ya < y_line + 3.f) ya += 0.1f;
        while (!is_lip(d.part_at(x, yb)) && yb > y_line - 3.f) yb -= 0.1f;
        if (!is_lip(d.part_at(x, ya)) || !is_lip(d.part_at(x, yb))) break;  // past the corner
        y_line = 0.5f * (ya + yb);
      }
      const float t = top(x, y_line);
      l.ch_x = x, l.ch_y = y_line;
      if (x < 12.f && t - l.ls > l.bow_rise) { l.bow_rise = t - l.ls; l.bow_peak_x = x; }
    }
    // Philtrum: across the lip 3 mm over the border (and 70 % of the way up to the subnasale), the
    // columns' crests and the groove between them.
    const Landmarks& m = measured();
    // (the crest: where the skin stands farthest before the chord 2.5 mm either side, so the
    // arch's own curve does not pull it to the midline)
    auto across = [&](float y, float& crest_x) {
      float best = -1e9f;
      for (float x = 1.5f; x < 9.f; x += 0.1f)
        if (const float r = z(x, y) - 0.5f * (z(x - 2.5f, y) + z(x + 2.5f, y)); r > best) { best = r; crest_x = x; }
      return z(crest_x, y) - z(0.f, y);
    };
    l.philtrum_groove = across(l.ls + 3.f, l.philtrum_crest_x);
    float unused = 0.f;
    l.philtrum_groove_high = across(l.ls + 0.7f * (m.subnasale - l.ls), unused);
    l.philtrum_length = std::hypot(m.subnasale - l.ls, m.subnasale_z - z(0.f, l.ls));
    // Profile lines: Sn-Pg' and Li-Pg'. Pg': the most forward midline point of the chin.
    glm::vec2 pg{0.f, -1e9f};
    for (float y = l.li - 8.f; y > m.menton + 2.f; y -= 0.1f)
      if (z(0.f, y) > pg.y) pg = {y, z(0.f, y)};
    auto ahead = [](glm::vec2 a, glm::vec2 b, glm::vec2 p) {  // of the line a-b, toward +z
      glm::vec2 n = glm::normalize(glm::vec2(-(b - a).y, (b - a).x));
      if (n.y < 0.f) n = -n;
      return glm::dot(p - a, n);
    };
    const glm::vec2 sn{m.subnasale, m.subnasale_z};
    glm::vec2 uls{0.f, -1e9f}, uli{0.f, -1e9f};
    for (float y = l.sto; y < m.subnasale; y += 0.1f) if (ahead(sn, pg, {y, z(0.f, y)}) > ahead(sn, pg, uls)) uls = {y, z(0.f, y)};
    for (float y = l.sto; y > pg.x; y -= 0.1f) if (ahead(sn, pg, {y, z(0.f, y)}) > ahead(sn, pg, uli)) uli = {y, z(0.f, y)};
    l.upper_protrusion = ahead(sn, pg, uls);
    l.lower_protrusion = ahead(sn, pg, uli);
    for (float y = uli.x; y > pg.x; y -= 0.1f) l.sulcus = std::max(l.sulcus, -ahead(uli, pg, {y, z(0.f, y)}));
    // The roll: each border against the most forward point of its red in profile.
    float front_u = -1e9f, front_l = -1e9f;
    for (float y = l.sto; y <= l.ls; y += 0.1f) front_u = std::max(front_u, z(0.f, y));
    for (float y = l.li; y <= l.sto; y += 0.1f) front_l = std::max(front_l, z(0.f, y));
    l.setback_upper = front_u - z(0.f, l.ls);
    l.setback_lower = front_l - z(0.f, l.li);
    // The white roll: the skin at the border over the chord 1.5 mm above and below it (the highest
    // within 1 mm of ls), against the same on the philtrum 3-5 mm above.
    auto bump = [&](float y) { return z(0.f, y) - 0.5f * (z(0.f, y + 1.5f) + z(0.f, y - 1.5f)); };
    l.white_roll = -1e9f, l.white_roll_philtrum = -1e9f;
    for (float y = l.ls - 1.f; y <= l.ls + 1.f; y += 0.1f) l.white_roll = std::max(l.white_roll, bump(y));
    for (float y = l.ls + 3.f; y <= l.ls + 5.f; y += 0.1f) l.white_roll_philtrum = std::max(l.white_roll_philtrum, bump(y));
    // The corner tucks in: in the horizontal section through it, behind the chord 4 mm either side.
    l.corner_tuck = 0.5f * (z(l.ch_x - 4.f, l.ch_y) + z(l.ch_x + 4.f, l.ch_y)) - z(l.ch_x, l.ch_y);
    const HeadLayout HL = head_layout(individual_measures(table(), {}), {}, load_sculpt(data_file("head/sculpt.tsv")));
    std::printf("lips: subnasale y %.1f (layout %.1f), stomion %.1f (layout %.1f), vermilion %.1f / %.1f, philtrum width %.1f\n", m.subnasale,
                HL.y_subnasale, l.sto, HL.y_stomion, HL.vermilion_upper, HL.vermilion_lower, 2 * HL.philtrum_half_width);
    std::printf("lips: vermilion upper %.1f / lower %.1f mm; mouth width %.1f; bow peaks %.1f apart, %.2f over ls; philtrum "
                "columns %.1f apart, groove %.2f (%.2f high), length sn-ls %.1f; protrusion ahead of Sn-Pg' upper %.1f / lower %.1f; "
                "mentolabial sulcus %.1f; border behind the red's front upper %.2f / lower %.2f; white roll %.2f (philtrum %.2f); corner tuck %.2f mm\n",
                l.ls - l.sto, l.sto - l.li, 2 * l.ch_x, 2 * l.bow_peak_x, l.bow_rise, 2 * l.philtrum_crest_x, l.philtrum_groove,
                l.philtrum_groove_high, l.philtrum_length, l.upper_protrusion, l.lower_protrusion, l.sulcus, l.setback_upper, l.setback_lower,
                l.white_roll, l.white_roll_philtrum, l.corner_tuck);
    return l;
  }();
  return v;
}

TEST(HeadProportions, VermilionHeights) {
  // ls-sto and sto-li seen from the front, as photogrammetry measures them [P]; the lower lip is
  // the fuller.
  EXPECT_NEAR(lips().ls - lips().sto, mean("upper_vermilion"), 1.2f);
  EXPECT_GT(lips().sto - lips().li, lips().ls - lips().sto + 2.f);
  EXPECT_NEAR(lips().sto - lips().li, mean("lower_vermilion"), 1.2f);
}

TEST(HeadProportions, MouthWidth) { EXPECT_NEAR(2 * lips().ch_x, mean("mouth_width"), 0.06f * mean("mouth_width")); }

TEST(HeadProportions, CupidsBowPeaksOverThePhiltralColumns) {
  // Two peaks beside the midline with the dip (ls) between them, as far apart as the philtral
  // columns that run down to them.
  const LipView& l = lips();
  EXPECT_GT(l.bow_rise, 0.8f);
  EXPECT_NEAR(2 * l.bow_peak_x, mean("philtrum_width"), 2.f);
  EXPECT_NEAR(2 * l.philtrum_crest_x, 2 * l.bow_peak_x, 3.f);  // (the cage's spokes there are 3.4 mm apart)
}

TEST(HeadProportions, PhiltrumColumnsAndGrooveUpToTheColumella) {
  const LipView& l = lips();
  EXPECT_NEAR(2 * l.philtrum_crest_x, mean("philtrum_width"), 2.5f);  // (the cage's spokes there are 3.4 mm apart)
  EXPECT_GT(l.philtrum_groove, 0.4f);
  EXPECT_GT(l.philtrum_groove_high, 0.2f);
  EXPECT_NEAR(l.philtrum_length, mean("philtrum_length"), 1.5f);
}

TEST(HeadProportions, LipsProtrudeAheadOfTheSubnasalePogonionLine) {
  // Upper ahead of the lower, each ahead of Sn-Pg' by the anthropometry's amount [C].
  const LipView& l = lips();
  EXPECT_NEAR(l.upper_protrusion, mean("upper_lip_protrusion"), 1.2f);
  EXPECT_NEAR(l.lower_protrusion, mean("lower_lip_protrusion"), 1.2f);
  EXPECT_GT(l.upper_protrusion, l.lower_protrusion + 0.3f);
}

TEST(HeadProportions, MentolabialSulcus) { EXPECT_NEAR(lips().sulcus, mean("mentolabial_sulcus"), 2.f); }

TEST(HeadProportions, VermilionRollsWithAWhiteRollAtItsBorder) {
  // In profile each red lip rolls back from its border to the lip line: the border lies near
  // the lip's most forward point (a lip stuck on the face as a plate stands well in front of
  // its border); and the border stands as a ridge.
  const LipView& l = lips();
  EXPECT_LT(l.setback_upper, 1.f);
  EXPECT_LT(l.setback_lower, 1.8f);
  EXPECT_GT(l.white_roll, 0.15f);
  EXPECT_GT(l.white_roll, l.white_roll_philtrum + 0.15f);
}

TEST(HeadProportions, CornersTuckIntoTheModiolus) { EXPECT_GT(lips().corner_tuck, 0.5f); }

}  // namespace
}  // namespace mien::scenes
