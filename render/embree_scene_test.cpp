#include "render/embree_scene.h"

#include <cmath>

#include <gtest/gtest.h>

namespace mien::render {
namespace {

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

}  // namespace
}  // namespace mien::render
