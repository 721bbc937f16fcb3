#pragma once
// Eyebrow and eyelash hairs as Embree round linear curves, grown on the triangles of the
// refined meshes tagged surface::Part::Brow and Part::Lash. Each hair's root is a fixed
// barycentric point of a fixed triangle and its growth direction is defined in rest space
// (Pref) and carried to the current pose through the triangle's deformation, so hairs ride on
// the skin: when the brow rises, its hairs rise with it. Pure function of the meshes and params.
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "render/scene.h"

namespace mien::render {

struct HairCurves {
  std::vector<glm::vec4> vertices;       // xyz mm, w radius mm
  std::vector<std::uint32_t> segments;   // index of each segment's first vertex
  std::vector<surface::Part> segment_part;  // Brow or Lash, per segment
  std::vector<std::uint32_t> strand_of_segment;
  size_t strand_count = 0;
};

HairCurves grow_hair(const std::vector<surface::RefinedMesh>& meshes, const SkinParams& params);

// Where a rest-space point sits in its brow, as a density 0..1 for the brow's hairs and the
// melanin of the skin under them. A real brow is not a patch of even density with hard edges: its
// lower border is fairly defined, its upper border feathers out, the medial head is sparse and
// the tail tapers (density more than hair length carries it). Each side's Brow-tagged triangles
// (rest space, Pref) are binned along x from the medial end to the tail, with the lowest and
// highest y in each bin; density() is 1 inside and falls smoothly to 0 at that outline over the
// lowest fifth of the height, the top third and the medial tenth, and to half over the tail's
// last 40 %; and it falls to 0 over the last kEdgeFadeMm before the tagged triangles' own edge,
// whose steps (the cage's faces) the bins' outline does not follow. 1 everywhere for a mesh
// without brows.
class BrowOutline {
 public:
  BrowOutline() = default;
  explicit BrowOutline(const surface::RefinedMesh& mesh);
  float density(glm::vec3 rest_p) const;

 private:
  static constexpr int kBins = 12;
  static constexpr float kCellMm = 0.5f, kEdgeFadeMm = 2.f;
  struct Side {
    float x0 = 1e9f, x1 = -1e9f;  // |x| of the medial end and of the tail
    std::vector<float> lo, hi;    // per bin along |x|: lowest and highest y
    // The distance (|x|, y) to the tagged region's edge on a kCellMm grid from grid0.
    glm::vec2 grid0{0.f};
    int nx = 0, ny = 0;
    std::vector<float> edge_distance;
    int bin(float ax) const;
    float distance_to_edge(float ax, float y) const;  // bilinear on the grid
  };
  Side side_[2];  // 0 = +X (the head's left)
};

// How far a rest-space point lies from its lid's margin. Lashes grow from the lid margin, in two
// or three rows within about half a millimetre of it, not over the whole strip tagged Lash (which
// runs from the margin a millimetre or more up the upper lid and down the lower, and further at
// its ends, so lashes grown over all of it started off the margin). The margin is the edge of the
// Lash region towards the eye opening: a boundary edge of the region's triangles (rest space)
// across which the way out of the region (from its triangle's centroid to the edge, square to
// the edge) heads towards the eye's centre, within 60 degrees in x, y; the region's other
// boundary edges lead up (or down) the lid, or along the margin at its ends. margin_distance()
// is the distance to the nearest vertex of those edges (0 on a side where none was found, so the
// whole strip grows lashes), root_density() the share of lashes kept there (1 within
// 0.6 kRowsMm, 0 from kRowsMm), and boost() the factor on the lash density that keeps each
// side's lash count (its Lash area times the density) when only that share grows. centre() is
// the eye's centre in x, y (its iris and pupil, from any of the meshes; without an eye, the
// centroid of that side's Lash triangles), from which the lashes fan out.
class LashBand {
 public:
  static constexpr float kRowsMm = 0.6f;
  LashBand() = default;
  LashBand(const std::vector<surface::RefinedMesh>& meshes, size_t m);  // the margin of meshes[m]
  glm::vec2 centre(float x) const { return side_[x >= 0.f ? 0 : 1].c; }
  float margin_distance(glm::vec3 rest_p) const;
  static float root_density(float distance_mm);
  float boost(float x) const { return side_[x >= 0.f ? 0 : 1].boost; }

 private:
  struct Side {
    glm::vec2 c{0.f};
    std::vector<glm::vec3> margin;
    float boost = 1.f;
  };
  Side side_[2];  // 0 = +X (the head's left)
};

}  // namespace mien::render
