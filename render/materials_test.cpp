#include "render/materials.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <utility>
#include <vector>
#include <fstream>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/files.h"
#include "core/math.h"
#include "render/hair.h"
#include "render/test_shapes.h"

namespace mien::render {
namespace {

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::path(MIEN_BINARY_DIR) / ("materials_test_" + name + ".json");
  std::ofstream(p) << text;
  return p;
}

TEST(Materials, DefaultFileLoads) {
  Scene s;
  load_default_materials(&s);
  const Material& skin = s.materials[static_cast<size_t>(surface::Part::Skin)];
  EXPECT_EQ(skin.kind, Material::Kind::Subsurface);
  EXPECT_EQ(skin.pattern, Material::Pattern::Skin);
  EXPECT_EQ(s.materials[static_cast<size_t>(surface::Part::Cornea)].kind, Material::Kind::Dielectric);
  EXPECT_NEAR(s.skin.ior, 1.4f, 1e-6f);
  EXPECT_NEAR(s.skin.mfp_mm.x, 1.30f, 1e-6f);  // Jensen skin1
  EXPECT_NEAR(s.skin.lobe_mix, 0.85f, 1e-6f);
}

TEST(Materials, BadFilesThrowInputErrorWithTheLine) {
  MaterialTable t{};
  SkinParams p;
  try {
    load_materials(write_temp("syntax", "{\n  \"skin\": {\n    \"melanin\": 0.1,,\n  }\n}\n"), &t, &p);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
  }
  try {
    load_materials(write_temp("range", "{\n\"skin\": {\n\"melanin\": 3.0\n}\n}\n"), &t, &p);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(std::string(e.what()).find("melanin"), std::string::npos);
  }
  EXPECT_THROW(load_materials(write_temp("key", "{\"skin\": {\"melanine\": 0.1}}"), &t, &p), InputError);
  EXPECT_THROW(load_materials(write_temp("part", "{\"parts\": {\"Nose\": {}}}"), &t, &p), InputError);
  EXPECT_THROW(load_materials(write_temp("kind", "{\"parts\": {\"skin\": {\"kind\": \"metal\"}}}"), &t, &p), InputError);
  EXPECT_THROW(load_materials(write_temp("vec", "{\"skin\": {\"mfp_mm\": [1, 2]}}"), &t, &p), InputError);
  EXPECT_THROW(load_materials("/nonexistent/materials.json", &t, &p), InputError);
}

TEST(Materials, TheShippedFileIsTheOneHomeOfEverySkinValue) {
  const std::string text = read_text_file(data_file("materials/default.json"));
  MaterialTable t{};
  SkinParams p;
  for (const std::string key : {"melanin", "roughness", "mfp_mm", "lash_radius_mm"}) {
    const size_t at = text.find("\"" + key + "\":");
    ASSERT_NE(at, std::string::npos) << key;
    std::string cut = text;
    cut.erase(at, cut.find('\n', at) + 1 - at);
    try {
      load_materials(write_temp("missing_" + key, cut), &t, &p);
      FAIL() << key << ": no throw";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("'skin' has no '" + key + "'"), std::string::npos) << e.what();
    }
  }
  const SkinParams d = default_skin();
  EXPECT_FLOAT_EQ(d.melanin, 0.018f);    // the values the file gives, nothing else
  EXPECT_FLOAT_EQ(d.roughness, 0.25f);
  EXPECT_EQ(d.lentigo_amount, 0.f);      // age terms: 0 for a young adult
}

TEST(Materials, PartsAreSpelledAsPartNameSpellsThem) {
  MaterialTable t{};
  SkinParams p;
  load_materials(write_temp("snake", "{\"parts\": {\"mouth_cavity\": {\"kind\": \"dielectric\"}}}"), &t, &p);
  EXPECT_EQ(t[static_cast<size_t>(surface::Part::MouthCavity)].kind, Material::Kind::Dielectric);
  EXPECT_THROW(load_materials(write_temp("camel", "{\"parts\": {\"MouthCavity\": {}}}"), &t, &p), InputError);
  for (int i = 0; i < static_cast<int>(surface::Part::Count); ++i) {
    surface::Part back = surface::Part::Count;
    ASSERT_TRUE(surface::part_from_name(surface::part_name(static_cast<surface::Part>(i)), &back));
    EXPECT_EQ(static_cast<int>(back), i);
  }
}

TEST(Materials, SrgbAlbedoIsConvertedToAcescg) {
  const glm::vec3 white = srgb_to_acescg(glm::vec3(1.f));
  EXPECT_NEAR(white.x, 1.f, 1e-4f);
  EXPECT_NEAR(white.y, 1.f, 1e-4f);
  EXPECT_NEAR(white.z, 1.f, 1e-4f);
  const glm::vec3 red = srgb_to_acescg({1.f, 0.f, 0.f});
  EXPECT_NEAR(red.x, 0.6131f, 1e-3f);
  EXPECT_NEAR(red.y, 0.0702f, 1e-3f);
}

TEST(Materials, ChromophoresDarkenAndRedden) {
  const glm::vec3 fair = skin_albedo(0.02f, 0.005f, 0.08f);
  const glm::vec3 dark = skin_albedo(0.3f, 0.005f, 0.08f);
  const glm::vec3 flushed = skin_albedo(0.02f, 0.05f, 0.08f);
  // Skin reflects red most, blue least.
  EXPECT_GT(fair.x, fair.y);
  EXPECT_GT(fair.y, fair.z);
  EXPECT_GT(fair.x, 0.35f);
  EXPECT_LT(fair.x, 0.8f);
  // Melanin darkens every channel, blue the most.
  for (int c = 0; c < 3; ++c) EXPECT_LT(dark[c], fair[c]);
  EXPECT_LT(dark.z / fair.z, dark.x / fair.x);
  // Blood absorbs green far more than red: redder.
  EXPECT_LT(flushed.y / flushed.x, fair.y / fair.x);
}

TEST(Materials, TabulatedSkinAlbedoMatchesTheSpectralModel) {
  Scene s;
  load_default_materials(&s);
  const MaterialContext mc(s);
  for (float m : {0.f, 0.013f, 0.05f, 0.2f, 0.59f, 0.8f})
    for (float b : {0.f, 0.004f, 0.03f, 0.11f, 0.29f}) {
      const glm::vec3 exact = skin_albedo(m, b, s.skin.epidermis_mm), table = mc.tabulated_albedo(m, b);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(table[c], exact[c], 0.004f + 0.01f * exact[c]) << m << " " << b;
    }
}

TEST(Materials, ProceduralMapsFollowRestPositionAndRegions) {
  Scene s;
  load_default_materials(&s);
  s.meshes = testing::head_blob(0.f, 0.f, 60, 90);
  const MaterialContext mc(s);
  auto at = [&](glm::vec3 pref, surface::Part part) {
    SurfaceHit h;
    h.p = h.pref = pref;
    h.ns = h.ng = glm::vec3(0.f, 0.f, 1.f);
    h.e1 = h.e1_rest = {1.f, 0.f, 0.f};
    h.e2 = h.e2_rest = {0.f, 1.f, 0.f};
    h.part = part;
    return mc.shade(h);
  };
  const glm::vec3 forehead(0.f, 75.f, 80.f);
  const ShadingPoint skin = at(forehead, surface::Part::Skin);
  const ShadingPoint lips = at(forehead, surface::Part::Lips);
  EXPECT_LT(lips.albedo.y / lips.albedo.x, skin.albedo.y / skin.albedo.x);  // redder lips
  {
    // Darker skin under the brows, inside their outline (render/hair.h), than the skin there:
    // the middle of the left brow's bounds.
    const surface::RefinedMesh& m = s.meshes[0];
    glm::vec3 lo(1e9f), hi(-1e9f);
    for (size_t t = 0; t < m.triangle_count(); ++t)
      for (int k = 0; k < 3; ++k)
        if (const glm::vec3 q = m.Pref[m.indices[t * 3 + static_cast<size_t>(k)]]; m.tri_parts[t] == surface::Part::Brow && q.x > 0.f)
          lo = glm::min(lo, q), hi = glm::max(hi, q);
    ASSERT_LT(lo.x, hi.x);
    const glm::vec3 c = 0.5f * (lo + hi);
    EXPECT_GT(BrowOutline(m).density(c), 0.5f);
    EXPECT_LT(at(c, surface::Part::Brow).albedo.x, at(c, surface::Part::Skin).albedo.x);
    // At the outline (the brow's medial end) the brow's skin is the skin around it.
    EXPECT_EQ(at(forehead, surface::Part::Brow).albedo.x, skin.albedo.x);
  }
  EXPECT_LT(lips.coat.alpha, skin.coat.alpha);                              // smoother lips
  // The map is a function of Pref: moving P alone changes nothing.
  SurfaceHit moved;
  moved.pref = forehead;
  moved.p = forehead + glm::vec3(0.f, 12.f, 0.f);
  moved.ns = moved.ng = {0.f, 0.f, 1.f};
  moved.e1 = moved.e1_rest = {1.f, 0.f, 0.f};
  moved.e2 = moved.e2_rest = {0.f, 1.f, 0.f};
  EXPECT_EQ(mc.shade(moved).albedo, skin.albedo);
  EXPECT_EQ(mc.shade(moved).n, skin.n);
  // The nose tip is redder than the forehead.
  const ShadingPoint nose = at(mc.landmark("nose.tip"), surface::Part::Skin);
  EXPECT_LT(nose.albedo.y / nose.albedo.x, skin.albedo.y / skin.albedo.x);
  // Wrinkle grooves are darker and tilt the normal across the groove.
  SurfaceHit groove = moved;
  groove.wrinkle = 0.5f;
  groove.wrinkle_gradient = {0.f, 0.4f, 0.f};
  const ShadingPoint g = mc.shade(groove);
  EXPECT_LT(g.albedo.x, skin.albedo.x);
  EXPECT_GT(g.n.y, skin.n.y + 0.2f);
}

TEST(Materials, LandmarksComeFromTheSceneOrTheHeadEngineersNames) {
  Scene s;
  s.meshes.push_back(testing::uv_sphere({0.f, 0.f, 0.f}, 90.f));
  s.landmarks["eye_l.inner"] = {15.f, 30.f, 80.f};
  s.landmarks["eye_l.outer"] = {45.f, 32.f, 70.f};
  s.landmarks["brow_r.mid"] = {-30.f, 45.f, 80.f};
  s.landmarks["cheek_l"] = {41.f, -9.f, 70.f};
  const MaterialContext mc(s);
  EXPECT_EQ(mc.landmark("eye_l.centre"), glm::vec3(30.f, 31.f, 75.f));  // between the corners
  EXPECT_EQ(mc.landmark("brow_r"), glm::vec3(-30.f, 45.f, 80.f));
  EXPECT_EQ(mc.landmark("cheek_l"), glm::vec3(41.f, -9.f, 70.f));       // given wins
  EXPECT_NEAR(mc.landmark("nose.tip").z, 90.f, 1.f);                    // frontmost skin point
  EXPECT_GT(mc.landmark("ear_l").x, 60.f);
  EXPECT_LT(mc.landmark("ear_r").x, -60.f);
}

TEST(Materials, PoresPerturbTheNormalAtPoreScale) {
  Scene s;
  load_default_materials(&s);
  const MaterialContext mc(s);
  int tilted = 0;
  for (int i = 0; i < 200; ++i) {
    SurfaceHit h;
    h.p = h.pref = {40.f + 0.05f * i, -10.f, 70.f};
    h.ns = h.ng = {0.f, 0.f, 1.f};
    h.e1 = h.e1_rest = {1.f, 0.f, 0.f};
    h.e2 = h.e2_rest = {0.f, 1.f, 0.f};
    const ShadingPoint sp = mc.shade(h);
    EXPECT_NEAR(glm::length(sp.n), 1.f, 1e-4f);
    EXPECT_GT(sp.n.z, 0.8f);
    tilted += sp.n.z < 0.999f;
  }
  EXPECT_GT(tilted, 5);
  EXPECT_LT(tilted, 200);
}

TEST(Hair, BrowsGrowOnBrowSkinAndRideWithIt) {
  SkinParams p = default_skin();
  const auto rest = testing::head_blob(0.f, 0.f, 80, 120);
  const auto raised = testing::head_blob(6.f, 0.f, 80, 120);
  const HairCurves a = grow_hair(rest, p), b = grow_hair(raised, p);
  ASSERT_GT(a.strand_count, 100u);
  EXPECT_EQ(a.strand_count, b.strand_count);  // same roots: a pure function of rest geometry
  EXPECT_EQ(a.vertices.size(), b.vertices.size());
  double rise = 0;
  for (size_t i = 0; i < a.vertices.size(); ++i) {
    EXPECT_GT(a.vertices[i].w, 0.f);
    rise += b.vertices[i].y - a.vertices[i].y;
  }
  rise /= static_cast<double>(a.vertices.size());
  EXPECT_GT(rise, 2.0);   // the hairs rose with the brows
  EXPECT_LT(rise, 6.5);
  // Brows sweep outwards: the tip is further from the midline than the root. (Lashes, which fan
  // out from the eye's centre, are not counted.)
  int brows = 0, outward = 0;
  for (size_t s = 0; s < a.strand_count; ++s) {
    if (a.segment_part[s * 4] != surface::Part::Brow) continue;
    ++brows;
    outward += std::abs(a.vertices[s * 5 + 4].x) > std::abs(a.vertices[s * 5].x);
  }
  ASSERT_GT(brows, 100);
  EXPECT_GT(outward, static_cast<int>(0.8 * brows));
  EXPECT_EQ(grow_hair(rest, p).vertices, a.vertices);
}

// Lashes leave the lid margin forwards (along the line of sight), tilted a little up or down,
// and curl away towards their tips; the lower ones are shorter. (They used to start along the
// lid's normal and curl up its surface, so from the front they stood up the lid like a comb.)
TEST(Hair, LashesLeaveTheLidForwardsAndCurlAway) {
  SkinParams p = default_skin();
  p.brow_density_per_mm2 = 0.f;
  const HairCurves h = grow_hair(testing::head_blob(0.f, 0.f, 160, 240), p);
  ASSERT_GT(h.strand_count, 20u);
  int upper = 0, lower = 0, up_ok = 0, down_ok = 0, forward = 0, first_forward = 0, curl = 0;
  double upper_len = 0, lower_len = 0;
  for (size_t s = 0; s < h.strand_count; ++s) {
    const glm::vec3 root(h.vertices[s * 5]), tip(h.vertices[s * 5 + 4]);
    const glm::vec3 first = glm::vec3(h.vertices[s * 5 + 1]) - root;
    const glm::vec3 last = tip - glm::vec3(h.vertices[s * 5 + 3]);
    EXPECT_EQ(h.segment_part[s * 4], surface::Part::Lash);
    forward += tip.z > root.z;
    first_forward += first.z > 2.f * std::abs(first.y);  // within about 27 degrees of forward
    double len = 0;
    for (int k = 0; k < 4; ++k) len += glm::length(glm::vec3(h.vertices[s * 5 + k + 1] - h.vertices[s * 5 + k]));
    const bool up = root.y > 28.f;
    // The last segment turns further up (or down) than the first: the lash curls.
    curl += up ? glm::normalize(last).y > glm::normalize(first).y : glm::normalize(last).y < glm::normalize(first).y;
    if (up) { ++upper; up_ok += tip.y > root.y; upper_len += len; }
    else { ++lower; down_ok += tip.y < root.y; lower_len += len; }
  }
  ASSERT_GT(upper, 0);
  ASSERT_GT(lower, 0);
  EXPECT_GT(up_ok, 0.9 * upper);
  EXPECT_GT(down_ok, 0.9 * lower);
  EXPECT_GT(forward, static_cast<int>(0.9 * h.strand_count));
  EXPECT_GT(first_forward, static_cast<int>(0.8 * h.strand_count));
  EXPECT_GT(curl, static_cast<int>(0.95 * h.strand_count));
  EXPECT_LT(lower_len / lower, 0.8 * upper_len / upper);
}

// An annulus of Lash triangles (radii 5-9 mm about (30, 20) on the head's left) around a hole,
// in a ring of coplanar skin out to 11 mm: the margin is the hole's edge (the outer edge goes on
// into smooth skin), lashes are kept within kRowsMm of it, and the boost restores the count of
// the whole annulus.
TEST(Hair, LashBandFindsTheMarginWhereTheLidEnds) {
  surface::RefinedMesh m;
  const int na = 144, nr = 24;
  auto radius = [](int j) { return j <= 16 ? 5.f + 4.f * static_cast<float>(j) / 16.f : 9.f + 0.25f * static_cast<float>(j - 16); };
  for (int j = 0; j <= nr; ++j)
    for (int i = 0; i < na; ++i) {
      const float a = 2.f * kPi * static_cast<float>(i) / na;
      m.P.emplace_back(30.f + radius(j) * std::cos(a), 20.f + radius(j) * std::sin(a), 80.f);
    }
  for (int j = 0; j < nr; ++j)
    for (int i = 0; i < na; ++i) {
      const auto v = static_cast<std::uint32_t>(j * na + i), v1 = static_cast<std::uint32_t>(j * na + (i + 1) % na);
      for (std::uint32_t k : {v, v1, v1 + na, v, v1 + na, v + na}) m.indices.push_back(k);
      const surface::Part part = j < 16 ? surface::Part::Lash : surface::Part::Skin;
      m.tri_parts.push_back(part);
      m.tri_parts.push_back(part);
    }
  const LashBand band({m}, 0);
  EXPECT_NEAR(band.centre(30.f).x, 30.f, 0.05f);
  EXPECT_NEAR(band.centre(30.f).y, 20.f, 0.05f);
  for (float a : {0.3f, 1.9f, 4.0f}) {
    auto at = [&](float r) { return glm::vec3(30.f + r * std::cos(a), 20.f + r * std::sin(a), 80.f); };
    EXPECT_LT(band.margin_distance(at(5.f)), 0.12f) << a;  // (to the nearest margin vertex)
    EXPECT_NEAR(band.margin_distance(at(5.5f)), 0.5f, 0.02f) << a;
    EXPECT_NEAR(band.margin_distance(at(8.9f)), 3.9f, 0.02f) << a;  // not the outer edge
  }
  EXPECT_FLOAT_EQ(LashBand::root_density(0.f), 1.f);
  EXPECT_FLOAT_EQ(LashBand::root_density(LashBand::kRowsMm), 0.f);
  // About half a millimetre of the annulus' 4 mm (its inner, shorter part) is kept.
  EXPECT_GT(band.boost(30.f), 8.f);
  EXPECT_LT(band.boost(30.f), 14.f);
}

// Lashes grow in rows at the lid margin (within LashBand::kRowsMm of it), as many as the
// density gives over the whole band tagged Lash. (They used to grow over all of the band, so
// from the front the lower ones started a millimetre or more under the margin.)
TEST(Hair, LashesGrowInRowsAtTheLidMargin) {
  SkinParams p = default_skin();
  p.brow_density_per_mm2 = 0.f;
  const auto meshes = testing::head_blob(0.f, 0.f, 160, 240);
  const HairCurves h = grow_hair(meshes, p);
  const LashBand band(meshes, 0);
  double area = 0;
  const surface::RefinedMesh& skin = meshes[0];
  for (size_t t = 0; t < skin.triangle_count(); ++t) {
    if (skin.tri_parts[t] != surface::Part::Lash) continue;
    const glm::vec3 a = skin.Pref[skin.indices[t * 3]], b = skin.Pref[skin.indices[t * 3 + 1]],
                    c = skin.Pref[skin.indices[t * 3 + 2]];
    area += 0.5 * glm::length(glm::cross(b - a, c - a));
  }
  const double expected = p.lash_density_per_mm2 * area;
  ASSERT_GT(expected, 40.0);
  EXPECT_NEAR(static_cast<double>(h.strand_count), expected, 0.15 * expected);
  for (size_t s = 0; s < h.strand_count; ++s) {
    const glm::vec3 r(h.vertices[s * 5]);
    EXPECT_LE(band.margin_distance(r), LashBand::kRowsMm + 0.05f) << "lash root at " << r.x << " " << r.y << " " << r.z;
  }
}

// A 40 x 10 mm patch of Brow triangles on the head's left (+X), 1 mm cells, with the cells of
// `skin_cells` (i, j) tagged Skin instead.
surface::RefinedMesh brow_patch(const std::vector<std::pair<int, int>>& skin_cells = {}) {
  surface::RefinedMesh m;
  const int nx = 40, ny = 10;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) m.P.emplace_back(10.f + static_cast<float>(i), static_cast<float>(j), 80.f);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const auto v = static_cast<std::uint32_t>(j * (nx + 1) + i), w = v + nx + 1;
      for (std::uint32_t k : {v, v + 1, w + 1, v, w + 1, w}) m.indices.push_back(k);
      const bool skin = std::find(skin_cells.begin(), skin_cells.end(), std::make_pair(i, j)) != skin_cells.end();
      m.tri_parts.push_back(skin ? surface::Part::Skin : surface::Part::Brow);
      m.tri_parts.push_back(skin ? surface::Part::Skin : surface::Part::Brow);
    }
  return m;
}

// A brow's density is 1 inside and falls to 0 at its outline (bottom, top, medial end) and to
// about half towards the tail, and to 0 at the tagged triangles' own edge.
TEST(Hair, BrowsThinOutTowardsTheirOutline) {
  const BrowOutline o(brow_patch());
  EXPECT_NEAR(o.density({25.f, 5.f, 80.f}), 1.f, 1e-5f);   // inside
  EXPECT_NEAR(o.density({25.f, 0.f, 80.f}), 0.f, 1e-5f);   // the lower border
  EXPECT_NEAR(o.density({25.f, 10.f, 80.f}), 0.f, 1e-5f);  // the upper border
  EXPECT_NEAR(o.density({10.f, 5.f, 80.f}), 0.f, 1e-5f);   // the medial end
  EXPECT_NEAR(o.density({47.f, 5.f, 80.f}), 0.546f, 0.01f);  // towards the tail
  EXPECT_NEAR(o.density({50.f, 5.f, 80.f}), 0.f, 1e-5f);     // the tail's end, the patch's edge
  const float low = o.density({25.f, 1.f, 80.f}), high = o.density({25.f, 9.f, 80.f});
  EXPECT_GT(low, 0.1f);
  EXPECT_LT(low, 0.9f);
  EXPECT_LT(high, low);  // the upper border feathers out over more of the height
  EXPECT_EQ(o.density({-25.f, 0.f, 80.f}), 1.f);  // no brow on that side: no outline
  // A step in the lower edge (the cells under x 30-35 are skin) inside one of the outline's bins
  // along x (33.3-36.7 mm): just above the step the bins' outline alone gives 0.65, the edge 0.
  std::vector<std::pair<int, int>> step;
  for (int i = 20; i < 25; ++i) step.emplace_back(i, 0);
  const BrowOutline stepped(brow_patch(step));
  EXPECT_LT(stepped.density({34.f, 1.2f, 80.f}), 0.05f);
  EXPECT_GT(stepped.density({36.f, 1.2f, 80.f}), 0.1f);  // past the step the brow goes on lower
  EXPECT_EQ(BrowOutline().density({25.f, 0.f, 80.f}), 1.f);

  // The hairs follow it: fewer roots in the patch's lowest millimetre than in a middle one.
  SkinParams p = default_skin();
  p.lash_density_per_mm2 = 0.f;
  p.brow_density_per_mm2 = 20.f;
  const HairCurves h = grow_hair({brow_patch()}, p);
  int bottom = 0, middle = 0;
  for (size_t s = 0; s < h.strand_count; ++s) {
    const float y = h.vertices[s * 5].y;
    bottom += y < 1.f;
    middle += y > 4.5f && y < 5.5f;
  }
  EXPECT_GT(middle, 200);
  EXPECT_LT(bottom, 0.5 * middle);
}

}  // namespace
}  // namespace mien::render
