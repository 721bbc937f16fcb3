#pragma once
// The auricle: a rigid part of the procedural head (it rides on the skull), because the ear
// stands away from the side of the head with a groove behind it (the cephaloauricular sulcus),
// which the skin cage — cast as rays from one centre inside the head — cannot hold.
//
// The ear is a thin closed shell over a disc: its lateral sheet carries the relief (the helix
// rolled round the top and back, the scapha inside it, the antihelix and its ridge, the concha
// bowl over the ear canal, the tragus in front of it, the antitragus and the lobe), its medial
// sheet follows it a tissue thickness behind, and the two meet at a rounded rim. The front third
// (tragus, crus of the helix, the concha's floor) is sunk into the side of the head; the back
// rim stands ear_protrusion out from it. Size from the anthropometry (ear_length along the long
// axis superaurale–subaurale, ear_width across it), placement and protrusion from the sculpt
// table (scenes/head/sculpt.tsv: ear_top, ear_z, ear_tilt, ear_protrusion).
#include <glm/vec3.hpp>

#include "scenes/head_shape.h"
#include "surface/control_mesh.h"

namespace mien::scenes {

// The ear's own frame for the left ear (+x side); the right ear mirrors it.
struct EarFrame {
  glm::vec3 centre;     // centre of the disc on the side plane (x: 0; the head surface gives x)
  glm::vec3 axis_long;  // unit, the long axis, from the lobe to the top (leans back by ear_tilt)
  glm::vec3 axis_wide;  // unit, across, from the back (helix) to the front (tragus)
  float half_length, half_width;
};
EarFrame ear_frame(const HeadLayout& L);

// The left (side = +1) or right (side = -1) auricle, in head space at rest, Part::Skin.
// `head` is the head's surface (its ear() root mound included) the ear is set on.
surface::ControlMesh make_ear(const HeadShape& head, float side, const char* name);

}  // namespace mien::scenes
