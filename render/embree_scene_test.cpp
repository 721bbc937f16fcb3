#include "render/embree_scene.h"

#include <bit>
#include <cmath>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "render/test_shapes.h"

namespace mien::render {
namespace {
using testing::plane;
using testing::uv_sphere;

// A unit square in z = 0 split as the subdivision writes a quad, (a,b,c), (a,c,d), and a lone
// triangle beside it; each vertex's uv is its (x, y) and its wrinkle depth its x + 2 y, so every
// interpolated attribute at a hit is known from the hit point.
Scene quad_and_triangle() {
  surface::RefinedMesh m;
  m.P = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},   // the quad's a, b, c, d
         {2, 0, 0}, {3, 0, 0}, {2, 1, 0}};             // the lone triangle
  for (const glm::vec3& p : m.P) {
    m.uv.push_back({p.x, p.y});
    m.wrinkle.push_back(p.x + 2.f * p.y);
    m.N.push_back({0, 0, 1});
  }
  m.indices = {0, 1, 2, 0, 2, 3, 4, 5, 6};
  m.tri_parts = {surface::Part::Skin, surface::Part::Lips, surface::Part::Skin};
  Scene s;
  s.meshes.push_back(m);
  s.brows_as_curves = false;
  return s;
}

TEST(EmbreeScene, QuadPairsAndLoneTrianglesHitWithTheTrianglesAttributes) {
  // Embree gets the triangle pair as one quad and the lone triangle as a degenerate quad; each
  // hit must map back to its own triangle (its part) and barycentrics (uv, wrinkle at the point).
  // (Skin and Lips share a walk group, so the pair stays in one geometry.)
  const Scene s = quad_and_triangle();
  const EmbreeScene accel(s, false);
  EXPECT_EQ(accel.triangle_count(), 3u);
  struct Probe { float x, y; surface::Part part; };
  for (const Probe& q : {Probe{0.7f, 0.2f, surface::Part::Skin}, Probe{0.2f, 0.7f, surface::Part::Lips},
                         Probe{0.9f, 0.6f, surface::Part::Skin}, Probe{0.1f, 0.95f, surface::Part::Lips},
                         Probe{2.2f, 0.3f, surface::Part::Skin}, Probe{2.6f, 0.1f, surface::Part::Skin}}) {
    for (float dz : {-1.f, 1.f}) {  // from either side
      SurfaceHit h;
      const Ray r{{q.x, q.y, 5.f * dz}, {0.f, 0.f, -dz}};
      ASSERT_TRUE(accel.intersect(r, 0.f, 100.f, &h)) << q.x << " " << q.y;
      EXPECT_NEAR(h.t, 5.f, 1e-5f);
      EXPECT_EQ(h.part, q.part) << q.x << " " << q.y;
      EXPECT_NEAR(h.uv.x, q.x, 1e-5f) << q.x << " " << q.y;
      EXPECT_NEAR(h.uv.y, q.y, 1e-5f) << q.x << " " << q.y;
      EXPECT_NEAR(h.wrinkle, q.x + 2.f * q.y, 1e-5f) << q.x << " " << q.y;
      EXPECT_NEAR(std::abs(h.ng.z), 1.f, 1e-6f);
      EXPECT_NEAR(h.ns.z, 1.f, 1e-6f);
    }
  }
  // Outside both: no hit (the lone triangle's repeated vertex adds no area).
  SurfaceHit h;
  EXPECT_FALSE(accel.intersect(Ray{{2.8f, 0.8f, 5.f}, {0.f, 0.f, -1.f}}, 0.f, 100.f, &h));
  EXPECT_FALSE(accel.intersect(Ray{{1.5f, 0.5f, 5.f}, {0.f, 0.f, -1.f}}, 0.f, 100.f, &h));
}

TEST(EmbreeScene, EachMeshsTissueIsAWalkBodyOfItsOwn) {
  // A head's sphere of skin with an ear-like sphere of skin sunk into its side (its own mesh,
  // as the ears are): from inside the head, a walk's ray (the head's walk mask) passes through
  // the buried part of the ear and ends on the head's own surface.
  Scene s;
  s.brows_as_curves = false;
  s.meshes.push_back(uv_sphere({0.f, 0.f, 0.f}, 10.f));
  s.meshes.push_back(uv_sphere({9.f, 0.f, 0.f}, 3.f));
  surface::RefinedMesh mixed = plane({0.f, 0.f, -20.f}, {0.f, 0.f, 1.f}, 4.f, surface::Part::Skin, 2);
  for (size_t t = 0; t < mixed.tri_parts.size() / 2; ++t) mixed.tri_parts[t] = surface::Part::Teeth;
  s.meshes.push_back(mixed);
  const EmbreeScene accel(s, false);
  SurfaceHit head, ear, inside;
  ASSERT_TRUE(accel.intersect(Ray{{0.f, 0.f, 50.f}, {0.f, 0.f, -1.f}}, 0.f, 100.f, &head));
  ASSERT_TRUE(accel.intersect(Ray{{50.f, 0.f, 0.f}, {-1.f, 0.f, 0.f}}, 0.f, 100.f, &ear));
  EXPECT_NEAR(head.t, 40.f, 0.1f);
  EXPECT_NEAR(ear.t, 38.f, 0.1f);
  EXPECT_EQ(std::popcount(head.walk), 1);
  EXPECT_EQ(std::popcount(ear.walk), 1);
  EXPECT_NE(head.walk, ear.walk);
  EXPECT_EQ(head.walk & (kMaskVisible | kMaskShadow | kMaskSurface), 0u);
  // Any surface: the ear's buried sheet, 6 mm out. The head's walk: the head's own skin at 10.
  ASSERT_TRUE(accel.intersect(Ray{{0.f, 0.f, 0.f}, {1.f, 0.f, 0.f}}, 0.f, 100.f, &inside, false, kMaskSurface));
  EXPECT_NEAR(inside.t, 6.f, 0.1f);
  ASSERT_TRUE(accel.intersect(Ray{{0.f, 0.f, 0.f}, {1.f, 0.f, 0.f}}, 0.f, 100.f, &inside, false, head.walk));
  EXPECT_NEAR(inside.t, 10.f, 0.1f);
  EXPECT_EQ(inside.walk, head.walk);
  // Two tissues of one mesh are two bodies; the teeth's is neither sphere's.
  std::set<unsigned> plane_bodies;
  for (float x : {-1.5f, -0.5f, 0.5f, 1.5f})
    for (float y : {-1.5f, -0.5f, 0.5f, 1.5f}) {
      SurfaceHit h;
      ASSERT_TRUE(accel.intersect(Ray{{x, y, -30.f}, {0.f, 0.f, 1.f}}, 0.f, 100.f, &h));
      EXPECT_NE(h.walk, head.walk);
      EXPECT_NE(h.walk, ear.walk);
      plane_bodies.insert(h.walk);
    }
  EXPECT_EQ(plane_bodies.size(), 2u);
}

TEST(EmbreeScene, WalkBodiesPastTheLastMaskBitShareTheirTissuesFirst) {
  // 40 separate skin squares: the first 29 bodies get bits 8 .. 2^31, the rest share the first
  // skin body's bit; every hit still has exactly one walk bit.
  Scene s;
  s.brows_as_curves = false;
  for (int i = 0; i < 40; ++i) s.meshes.push_back(plane({3.f * static_cast<float>(i), 0.f, 0.f}, {0.f, 0.f, 1.f}, 2.f));
  const EmbreeScene accel(s, false);
  std::vector<unsigned> walk;
  for (int i = 0; i < 40; ++i) {
    SurfaceHit h;
    ASSERT_TRUE(accel.intersect(Ray{{3.f * static_cast<float>(i), 0.f, 5.f}, {0.f, 0.f, -1.f}}, 0.f, 100.f, &h)) << i;
    EXPECT_EQ(std::popcount(h.walk), 1) << i;
    walk.push_back(h.walk);
  }
  EXPECT_EQ(walk[0], kMaskFirstWalk);
  EXPECT_EQ(walk[28], 1u << 31);
  EXPECT_EQ(std::set<unsigned>(walk.begin(), walk.begin() + 29).size(), 29u);
  for (int i = 29; i < 40; ++i) EXPECT_EQ(walk[static_cast<size_t>(i)], walk[0]) << i;
}

}  // namespace
}  // namespace mien::render
