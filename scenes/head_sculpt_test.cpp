#include "scenes/head_sculpt.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/files.h"
#include "scenes/head_generator.h"

namespace mien::scenes {
namespace {

using surface::ControlMesh;

std::string shipped() { return read_text_file(data_file("head/sculpt.tsv")); }

// The shipped table with `key`'s line replaced by `line` (or dropped when line is empty).
std::string with_line(const std::string& key, const std::string& line) {
  std::string out, l;
  std::istringstream in(shipped());
  while (std::getline(in, l)) {
    if (l.rfind(key + " ", 0) == 0) {
      if (!line.empty()) out += line + "\n";
    } else {
      out += l + "\n";
    }
  }
  return out;
}

TEST(HeadSculpt, ShippedTableParses) {
  const HeadSculpt s = parse_sculpt(shipped(), "sculpt.tsv");
  ASSERT_GE(s.profile.size(), 3u);
  for (size_t k = 1; k < s.profile.size(); ++k) EXPECT_GT(s.profile[k].u, s.profile[k - 1].u);
  EXPECT_GT(s.white_roll, 0.f);  // the vermilion border is a ridge
}

TEST(HeadSculpt, RejectsMalformedTables) {
  EXPECT_THROW(parse_sculpt(with_line("cupid_bow", ""), "t.tsv"), InputError);               // missing key
  EXPECT_THROW(parse_sculpt(with_line("cupid_bow", "cupid_bow abc"), "t.tsv"), InputError);  // not a number
  EXPECT_THROW(parse_sculpt(with_line("cupid_bow", "cupid_bow 99"), "t.tsv"), InputError);   // impossible
  EXPECT_THROW(parse_sculpt(with_line("cupid_bow", "cupid_bow 1 2"), "t.tsv"), InputError);  // extra value
  EXPECT_THROW(parse_sculpt(shipped() + "nose_hook 3\n", "t.tsv"), InputError);              // unknown key
  EXPECT_THROW(parse_sculpt(shipped() + "cupid_bow 1\n", "t.tsv"), InputError);              // given twice
  EXPECT_THROW(parse_sculpt(shipped() + "profile 0.5 1 30\n", "t.tsv"), InputError);         // u not increasing
  try {
    parse_sculpt("arch_radius 38\nprofile 0 1\n", "t.tsv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2);
  }
}

const surface::HeadModel& head() {
  static const surface::HeadModel h = generate_head({});
  return h;
}
glm::vec3 at(const std::string& lm) { return head().skin.points[head().skin.landmark(lm)]; }

// Largest |x| of the skin's vertices in the band y0 +- 3 mm, in front of z_min.
float half_width(float y0, float z_min = -1e9f) {
  float w = 0.f;
  for (const auto& p : head().skin.points)
    if (std::fabs(p.y - y0) < 3.f && p.z > z_min) w = std::max(w, std::fabs(p.x));
  return w;
}

// The cage's half-width at height y0 where its edges cross that height (the neck's rows lie 16-18
// mm apart, so none need lie within a few millimetres of it), over the points in front of z_min.
float section_half_width(float y0, float z_min = -1e9f) {
  const ControlMesh& m = head().skin;
  float w = 0.f;
  size_t off = 0;
  for (int f = 0; f < m.face_count(); ++f) {
    const int n = m.face_vertex_counts[f];
    for (int k = 0; k < n; ++k) {
      const glm::vec3 a = m.points[m.face_vertex_indices[off + k]], b = m.points[m.face_vertex_indices[off + (k + 1) % n]];
      if ((a.y < y0) == (b.y < y0)) continue;
      const glm::vec3 q = a + (b - a) * ((y0 - a.y) / (b.y - a.y));
      if (q.z > z_min) w = std::max(w, std::fabs(q.x));
    }
    off += static_cast<size_t>(n);
  }
  return w;
}

TEST(HeadSculpt, MouthFollowsTheDentalArch) {
  // The corners sink back into the cheeks; the lips stand before the skin around them.
  EXPECT_GT(at("lip.upper_mid").z - at("mouth.corner_l").z, 8.f);
  EXPECT_GT(at("lip.lower_mid").z - at("mouth.corner_l").z, 6.f);
  // The mentolabial sulcus is a soft dip, not a cleft: the midline between lower lip and chin
  // never falls more than 6 mm behind the chin (below the tucked inner-lip rings).
  const ControlMesh& m = head().skin;
  int n = 0;
  for (const auto& p : m.points)
    if (std::fabs(p.x) < 0.3f && p.z > 60.f && p.y < at("lip.lower_mid").y - 8.f && p.y > at("chin").y) {
      EXPECT_GT(p.z, at("chin").z - 6.f) << p.y;
      ++n;
    }
  EXPECT_GE(n, 2);
}

TEST(HeadSculpt, VermilionIsLensShapedWithACupidsBow) {
  // mouth.ring2 is the vermilion border: tall at the middle, closing in on the corners, and on
  // the upper lip higher at the bow peaks than at the philtrum's dip.
  const ControlMesh& m = head().skin;
  const auto* border = m.find_loop("mouth.ring2");
  ASSERT_NE(border, nullptr);
  const float y_line = 0.5f * (at("mouth.corner_l").y + at("mouth.corner_r").y);
  const float half = at("mouth.corner_l").x;
  float mid_up = 0.f, mid_down = 0.f, corner = 0.f, peak = -1e9f, dip = -1e9f;
  for (int v : border->vertices) {
    const glm::vec3 p = m.points[v];
    const float h = p.y - y_line, ax = std::fabs(p.x);
    if (ax < 1.f) (h > 0.f ? mid_up : mid_down) = std::max(h > 0.f ? mid_up : mid_down, std::fabs(h));
    if (ax > 0.85f * half) corner = std::max(corner, std::fabs(h));
    if (h > 0.f && ax < 1.f) dip = std::max(dip, h);
    if (h > 0.f && ax > 4.f && ax < 8.f) peak = std::max(peak, h);
  }
  EXPECT_GT(mid_up, 5.f);
  EXPECT_GT(mid_down, mid_up);         // the fuller lower lip (at the midline, under the bow's dip)
  EXPECT_LT(corner, 0.5f * mid_up);    // the red ends in the corners
  EXPECT_GT(peak, dip);                // cupid's bow
  // Every face between the lip line and the border is vermilion.
  size_t off = 0;
  const std::set<int> inner(m.find_loop("mouth.ring0")->vertices.begin(), m.find_loop("mouth.ring0")->vertices.end());
  int lips = 0;
  for (int f = 0; f < m.face_count(); ++f) {
    bool touches = false;
    for (int k = 0; k < m.face_vertex_counts[f]; ++k) touches |= inner.count(m.face_vertex_indices[off + k]) > 0;
    if (touches && m.face_parts[f] == surface::Part::Lips) ++lips;
    off += m.face_vertex_counts[f];
  }
  EXPECT_GE(lips, static_cast<int>(2 * inner.size()));  // outside (ring0-1) and the tucked inner lip
}

TEST(HeadSculpt, JawTapersAndTheNeckIsAdultWidth) {
  const float gonion = half_width(at("jaw.angle_l").y, 0.f);
  const float chin_level = half_width(at("chin").y, 0.f);
  EXPECT_LT(chin_level, 0.75f * gonion);  // a jaw line, not a block
  // Half-way between the chin and the cut the neck is 100..125 mm wide, and it widens to the cut.
  const auto* cut = head().skin.find_loop("neck.cut");
  ASSERT_NE(cut, nullptr);
  const float y_cut = head().skin.points[cut->vertices[0]].y;
  const float mid = section_half_width(0.5f * (y_cut + at("chin").y) - 10.f);
  EXPECT_GT(2.f * mid, 100.f);
  EXPECT_LT(2.f * mid, 125.f);
  EXPECT_GT(section_half_width(y_cut + 1.f), mid + 2.f);
}

TEST(HeadSculpt, NoseBaseShowsNostrils) {
  const ControlMesh& m = head().skin;
  int lined = 0;
  size_t off = 0;
  for (int f = 0; f < m.face_count(); ++f) {
    if (m.face_parts[f] == surface::Part::MouthCavity) {
      glm::vec3 c(0.f);
      for (int k = 0; k < m.face_vertex_counts[f]; ++k) c += m.points[m.face_vertex_indices[off + k]];
      c /= static_cast<float>(m.face_vertex_counts[f]);
      // under the nose, between the wings, off the midline (two openings, not one)
      EXPECT_LT(c.y, at("nose.tip").y);
      EXPECT_GT(c.y, at("lip.upper_mid").y);
      EXPECT_LT(std::fabs(c.x), at("nose.wing_l").x);
      EXPECT_GT(std::fabs(c.x), 2.f);
      ++lined;
    }
    off += m.face_vertex_counts[f];
  }
  EXPECT_GE(lined, 2);
  EXPECT_EQ(lined % 2, 0);  // mirror pairs
}

}  // namespace
}  // namespace mien::scenes
