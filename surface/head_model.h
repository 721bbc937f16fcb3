#pragma once
// HeadModel: what the head generator (scenes/head_generator) gives the later stages. Plain data:
// the skin cage with its landmarks and loops, the separate rigid parts (eyes, teeth, tongue,
// mouth cavity) and the pivots the face rig rotates them about.
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "surface/control_mesh.h"

namespace mien::surface {

struct HeadParams {
  float age = 35.f;        // years, 20..90: wrinkle depth, skin elasticity
  float sex = 0.5f;        // 0 female .. 1 male, a continuous shape mix
  unsigned seed = 1;       // individual variation (±5 % proportions)
  float skin_tone = 0.3f;  // 0 very light .. 1 very dark (melanin fraction)
};

// How a rigid part moves with the face.
enum class Attachment { Skull, Jaw, EyeLeft, EyeRight };

struct RigidPart {
  ControlMesh mesh;          // rest positions in head space
  Attachment attachment = Attachment::Skull;
  bool soft_tissue = false;  // ages with the skin (scenes/head_ageing): the ears
};

struct HeadModel {
  HeadParams params;
  ControlMesh skin;                 // face, scalp, ears, neck, lids, lips: the spring network
  std::vector<RigidPart> parts;     // eyes (sclera/iris/pupil/cornea), teeth, tongue, cavity
  glm::vec3 eye_center_l{0.f}, eye_center_r{0.f};  // eyeball rotation centres
  float eye_radius = 12.f;
  glm::vec3 jaw_pivot{0.f};         // temporomandibular axis midpoint
  glm::vec3 jaw_axis{1.f, 0.f, 0.f};
  glm::vec3 neck_pivot{0.f};        // head rotation centre (atlanto-occipital joint)
};

}  // namespace mien::surface
