#pragma once
// Soft-tissue ageing: the one step between the head generator and the rig that moves the skin
// cage's regions with age (brow ptosis, upper-lid hooding, lower-lid bags and tear trough, malar
// descent and the deeper nasolabial fold, jowls, thinner and longer lips, a drooping nose tip,
// longer ears, a lax neck). Every effect is a row of data (scenes/head/ageing.tsv): a smooth
// (Gaussian) region around a landmark, a displacement (a direction, the vertex normal, or a
// squeeze toward the region centre) and an amount that starts at an onset age and grows at a
// rate per year up to a maximum, with its source. Effects on a "_l" landmark are mirrored onto
// the "_r" one, so the cage stays mirror symmetric. Only `skin.points` move (topology, landmarks,
// loops and the rigid parts are kept, but for the ears, which age like the skin), so every later stage sees an ordinary, older head.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "surface/head_model.h"

namespace mien::scenes {

struct AgeingEffect {
  enum class Mode { Move, Normal, Squeeze };
  enum class Only { Any, Lips, NotLips, Ears };
  std::string name;
  std::string landmark;          // centre of the region (a "_l" landmark is mirrored to "_r")
  glm::vec3 offset{0.f};         // from the landmark, mm (x toward the landmark's side)
  glm::vec3 radius{10.f};        // Gaussian radii, mm: w = exp(-|((p - c) / radius)|^2)
  Only only = Only::Any;         // which vertices: any, those on lip (vermilion) faces, or not
                                 // (all of the skin's), or the ears' (the soft-tissue parts')
  Mode mode = Mode::Move;
  glm::vec3 dir{0.f, -1.f, 0.f}; // Move: unit direction (x toward the side); Normal: dir.x is the
                                 // sign (+1 out); Squeeze: per-axis weights of the squeeze
  float onset = 30.f;            // age (years) at which it starts
  float rate = 0.f;              // per year: mm (Move, Normal) or fraction (Squeeze)
  float max = 0.f;               // cap of the amount, same unit as rate
  std::string source;            // the primary source
  bool mirrored() const;         // the landmark is a left one with a right twin
  // Amount at `age`: min(max, rate * max(0, age - onset)).
  float amount(float age) const;
};

struct SoftTissueAgeing {
  std::vector<AgeingEffect> effects;
  // Parses scenes/head/ageing.tsv; throws InputError(file, line, what).
  static SoftTissueAgeing parse(std::string_view text, const std::string& file_name);
  static SoftTissueAgeing load(const std::filesystem::path& path);
  static SoftTissueAgeing load_default();  // data_file("head/ageing.tsv")
  const AgeingEffect* find(const std::string& name) const;
};

// Per skin vertex, the displacement the table gives at `age` (mm), summed over the effects.
// Throws std::out_of_range naming a landmark the head does not have.
std::vector<glm::vec3> ageing_displacements(const surface::HeadModel& head, const SoftTissueAgeing& table, float age);
// The same for the vertices of `mesh` (a soft-tissue rigid part, the ears), its regions placed
// on head.skin's landmarks.
std::vector<glm::vec3> ageing_displacements(const surface::HeadModel& head, const surface::ControlMesh& mesh,
                                            const SoftTissueAgeing& table, float age);
// Moves head.skin.points, and the points of the parts marked soft_tissue, by their
// ageing_displacements at head.params.age.
void age_soft_tissue(surface::HeadModel& head, const SoftTissueAgeing& table);

}  // namespace mien::scenes
