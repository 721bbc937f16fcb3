#pragma once
// EmbreeScene: the acceleration structure for one frame. In: the Scene's refined meshes (copied
// into Embree buffers) and the hairs grown on them (render/hair.h). Out: closest hits with the
// interpolated shading attributes (position, normals, uv, rest position, part, wrinkle depth and
// its surface gradient) and shadow-ray occlusion. Built with RTC_SCENE_FLAG_ROBUST, quality HIGH
// for final frames and MEDIUM otherwise. The cornea lets shadow rays through (ray mask) so that
// the iris is lit through it; camera rays and their specular chains refract at it, rays after
// a diffuse vertex pass through it as shadow rays do (render/integrator.h).
#include <cstdint>
#include <vector>

#include <embree3/rtcore.h>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "render/camera.h"
#include "render/hair.h"
#include "render/scene.h"

namespace mien::render {

struct SurfaceHit {
  float t = 0.f;
  glm::vec3 p{0.f}, ng{0.f}, ns{0.f};  // geometric and shading normals (unit, not flipped)
  glm::vec3 pref{0.f};
  glm::vec2 uv{0.f};
  surface::Part part = surface::Part::Skin;
  unsigned walk = 0;                    // the ray mask of the walk body the hit is on (EmbreeScene)
  bool hair = false;                    // a brow/lash curve
  glm::vec3 hair_tangent{0.f};
  float wrinkle = 0.f;                  // mm
  glm::vec3 wrinkle_gradient{0.f};      // world-space gradient of the wrinkle depth (mm/mm)
  float crease = 0.f;                   // wrinkle crease sharpness / 10 (RefinedMesh::crease)
  // Triangle edges in world and rest space: carry rest-space gradients to world space.
  glm::vec3 e1{0.f}, e2{0.f}, e1_rest{0.f}, e2_rest{0.f};
};

// Throws std::invalid_argument naming the first inconsistency of a refined mesh (index out of
// range, per-vertex or per-triangle array of the wrong size, non-finite position).
void check_mesh(const surface::RefinedMesh& mesh, size_t index);

// World-space gradient (in the triangle's plane) of a scalar whose differences along the edges
// e1, e2 are d1, d2.
glm::vec3 surface_gradient(glm::vec3 e1, glm::vec3 e2, float d1, float d2);

class EmbreeScene {
 public:
  EmbreeScene(const Scene& scene, bool high_quality);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // Closest hit of the ray in (t_near, t_far); `coherent` for camera rays.
  bool intersect(const Ray& ray, float t_near, float t_far, SurfaceHit* hit,
                 bool coherent = false, unsigned mask = 1u) const;
  // True when anything that casts shadows lies on the segment (t_near, t_far).
  bool occluded(const Ray& ray, float t_near, float t_far) const;

  RTCScene handle() const { return scene_; }
  glm::vec3 bounds_min() const { return lo_; }
  glm::vec3 bounds_max() const { return hi_; }
  size_t triangle_count() const { return triangles_; }
  size_t hair_strand_count() const { return hair_.strand_count; }

 private:
  struct Geometry {
    int mesh = -1;                    // index into meshes_, or -1 for hair
    unsigned walk = 0;                // its walk body's mask bit
    std::vector<std::uint32_t> tris;  // primID -> its two triangles of the mesh (2 per quad)
  };
  static constexpr std::uint32_t kNoTriangle = ~std::uint32_t{0};
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  const std::vector<surface::RefinedMesh>* meshes_;
  std::vector<Geometry> geometries_;  // by geomID
  HairCurves hair_;
  glm::vec3 lo_{1e30f}, hi_{-1e30f};
  size_t triangles_ = 0;
};

// Ray masks: everything that camera/bounce rays see, what shadow rays see, and the surfaces
// that bound a subsurface walk (triangles, not hairs).
inline constexpr unsigned kMaskVisible = 1u, kMaskShadow = 2u, kMaskSurface = 4u;
// A subsurface walk is bounded only by the surfaces of its own body: one tissue of one mesh (as
// Cycles keeps a walk inside its object). The tissues are skin (skin, lips, scalp, brow and lash
// skin), the eye, the teeth and the rest of the mouth: so a walk under the chin does not end on
// the mouth cavity or the teeth behind it, and one in the cheek does not end on the buried root
// of an ear (a mesh of its own, sunk into the head's skin), which left a dark line round the ear.
// Each body gets its own mask bit (SurfaceHit::walk), from kMaskFirstWalk up; past the last bit
// the bodies of a tissue share its first bit.
inline constexpr unsigned kMaskFirstWalk = 8u;

}  // namespace mien::render
