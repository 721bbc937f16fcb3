#pragma once
// HeadSculpt: the sculpting constants of the procedural head that are not anthropometric
// measurements — the midline profile and dental arch of the lower face, lip fullness and
// cupid's bow, chin and jaw taper, neck flare, lid opening, nostrils and alae — read from
// scenes/head/sculpt.tsv ("key value ..." lines, mm unless noted). Owns no geometry: the head
// shape (head_shape) reads these numbers when it evaluates its field.
#include <filesystem>
#include <string>
#include <vector>

namespace mien::scenes {

// One row of the lower-face profile: u = 0 at the subnasale, 1 at the menton (linear in y);
// dz = forward offset of the midline surface from the nasion depth (mm); arch = half-width of
// the dental arch there (mm; the lateral curvature radius is arch^2 / arch_depth).
struct ProfileRow { float u, dz, arch; };

struct HeadSculpt {
  std::vector<ProfileRow> profile;   // sorted by u
  float arch_radius = 38.f;          // curvature radius of the muzzle across the mouth
  float muzzle_blend = 8.f;          // smooth-union radius of the muzzle into the face
  float upper_lip_height = 4.6f, upper_lip_depth = 7.5f, upper_lip_forward = 4.5f;
  float lower_lip_height = 5.8f, lower_lip_depth = 7.5f, lower_lip_forward = 4.f;
  float cupid_bow = 0.9f;            // rise of the vermilion border at the bow peaks
  float upper_lip_lean = 0.5f;       // the upper lip's skin above the border leans back by this per mm (after a 3 mm ease)
  float white_roll = 0.4f;           // the vermilion border (mouth.ring2) stands this far proud of the skin
  float commissure_tuck = 1.f;       // the corners of the mouth sink this far into the modiolus
  float philtrum_depth = 0.8f;       // groove between the philtral columns
  float jaw_taper = 0.45f;           // mandible half-width at the menton / at the gonion
  float cheek_hollow = 4.f;          // face block pulled in below the cheekbones
  float neck_flare = 14.f;           // extra neck half-width at the cut (toward the shoulders)
  float neck_fade = -10.f;           // height over the menton where the neck's column fades in front
  float neck_rise = 90.f;            // ... and behind the jaw angle (its sides and back rise to the skull base)
  float nape_depth = 5.f;            // the neck's back stands this much further back at the top of the rise
  float cheekbone_blend = 14.f;      // smooth-union radius of the cheekbones into the face
  float cheekbone_depth = 18.f;      // forward radius of the cheekbone (malar) form
  float lid_cage_upper = 1.5f, lid_cage_lower = 0.5f;  // cage lid margin beyond the anthropometric
                                     // margin (MRD1 / MRD2): the subdivided margin rounds inward
  float lid_thickness = 2.f;         // lid margin thickness (the tucked inner lid ring's depth)
  float lid_crease_depth = 0.6f;     // depth of the upper-lid crease (superior palpebral sulcus)
  float eye_forward = 1.5f;          // eyeball (and lids) forward of the old socket depth
  float brow_depth = 9.f;            // forward radius of the brow ridge
  float brow_height = 9.f;           // brow ridge (supraorbital rim) centre above the nasion
  float brow_arch = 2.f;             // rise of the eyebrow band at its peak over its ends
  float brow_thickness = 4.6f;       // half-height of the eyebrow band at its head
  float cheek_fullness = 16.f;       // radius of the malar-buccal soft-tissue mass under the cheekbone
  float infraorbital_fill = 0.f;     // forward radius, from the eyeball centre's depth, of the soft tissue
                                     // over the lower orbital rim (0: none, the orbit's carve shows as a trough)
  float brow_tail_rise = 0.5f;       // the tail's lower border over the head's
  float glabella_height = 7.f;       // the glabella's form above the nasion
  float cranium_breadth_offset = 0.f;  // cranium half-breadth over the anthropometric one
  float jaw_back = -10.f;            // z of the ramus's back border
  float jaw_square = 3.f;            // mandible superellipse exponent (higher: a sharper gonial angle)
  float ear_top = 3.f;               // the ellipse's top above the eyebrow line
  float ear_z = -8.f;                // z of the auricle's centre
  float ear_tilt = 15.f;             // the auricle's long axis leans back by this (degrees)
  float ear_protrusion = 20.f;       // the helix's back rim out from the side of the head
  float vestibule_depth = 7.f;       // the nostril's vestibule, up from the rim to its dark end
  float nostril_axis = 42.f;         // the nostril's long axis off the midline, degrees (toward the tip)
  float nostril_taper = 0.35f;       // the teardrop: the opening narrows by this toward the tip
  float alar_crease_depth = 1.2f;    // the alar-facial groove round the ala's base
  float supra_alar_depth = 0.8f;     // the alar crease over the ala, parting it from the sidewall and lobule
  float alar_cage = 0.4f;            // the ala's implicit face stands this far beyond alare (subdivision draws it in)
  float nostril_ratio = 1.45f;       // the opening's length over its width
  float nostril_cage = 1.f;          // the cage's rim beside the columella stands this far inside the opening
  float subnasale_fill = 2.f;        // the columella's blend into the lip stands this far before the profile
  std::string source;                // file it came from, for errors
};

// Parses "key value..." lines (# comments); every key of HeadSculpt must be present exactly
// once ("profile u dz arch" lines at least three, u increasing). Throws InputError(file, line)
// for malformed lines, unknown or missing keys, and impossible values.
HeadSculpt parse_sculpt(const std::string& text, const std::string& file);
HeadSculpt load_sculpt(const std::filesystem::path& path);

}  // namespace mien::scenes
