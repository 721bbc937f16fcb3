#pragma once
// Muscles: the face's force fields as data. Reads the muscle definitions (scenes/tables/
// muscles.tsv), the AU -> muscle table (au_muscles.tsv) and the muscle x muscle link table
// (muscle_links.tsv), resolves every landmark-relative point on a HeadModel and precomputes
// each muscle's field over the skin vertices. Six force types (paper 6.1): point attraction,
// point repulsion, linear (Waters 1987), sheet, sphincter (Parke & Waters) and rotation (jaw,
// lids); several definition lines with one name gather into a complex muscle.
//
// In: HeadModel (landmarks, loops, pivots) + table files. Out: MuscleSystem, which turns a
// FacePose into per-muscle activations (AU table, then links) and activations into, per skin
// vertex, an anchor displacement (rotations move the skin's attachment) and a force
// displacement (the other types), both in mm. Owns no simulation state.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "anim/tracks.h"
#include "surface/head_model.h"

namespace mien::anim {

enum class ForceType { PointAttraction, PointRepulsion, Linear, Sheet, Sphincter, Rotation };
const char* force_type_name(ForceType t);

// One force field; its displacement at full activation is precomputed per affected vertex.
struct MuscleComponent {
  ForceType type = ForceType::Linear;
  std::vector<int> nodes;              // affected skin vertices
  std::vector<glm::vec3> full;         // non-rotation: displacement at activation 1, mm
  std::vector<float> angle;            // rotation: angle at activation 1 per node, radians
  glm::vec3 pivot{0.f}, axis{1.f, 0.f, 0.f};
  float max_angle = 0.f;               // rotation: radians at activation 1 (for rigid parts)
  // rotation with `seal=yes`: it only takes back the opening that the other rotations about the
  // same pivot and axis give a node (the lips' marginal part against the jaw), never turning the
  // skin past its rest position.
  bool seal = false;
  // rotation with `lid=`: the lid it turns. With `closes=yes` it closes that lid and takes
  // precedence (AU45 over AU5): the lid's other rotations give way by its activation, and the
  // lid's rigid shell (the tarsal plate: the first `shell=` rings and the tucked ring) holds its
  // nodes to the turned position by `hold` (per node, 0..1) over the skin pulling at them.
  std::string lid;
  bool closes = false;
  std::vector<float> hold;             // closing lid: per node (parallel to nodes), 0 = not held
};

struct Muscle {
  std::string name;                    // e.g. "zygomaticus_major_l"
  std::vector<MuscleComponent> components;
  std::string drives;                  // "jaw" when the muscle also rotates the lower teeth/tongue
};

struct MuscleSystem {
  std::vector<Muscle> muscles;
  // au_table[au] = (muscle index, weight)
  std::array<std::vector<std::pair<int, float>>, kMaxAu> au_table;
  // links[i] = (j, L_ij): muscle j drives muscle i by L_ij
  std::vector<std::vector<std::pair<int, float>>> links;
  int vertex_count = 0;

  int find(const std::string& name) const;  // -1 when absent
  // AU intensities -> activations (sum of weight*intensity, capped at 1), then the links.
  std::vector<float> activations(const FacePose& pose) const;
  // a'_i = min(1, a_i + sum_j L_ij a_j) (one pass, on the un-linked activations).
  std::vector<float> apply_links(const std::vector<float>& a) const;
  // Per-vertex anchor displacement (rotations) and force displacement (other types) for the
  // given activations; both arrays are resized to vertex_count and overwritten. A closing lid
  // rotation (closes=yes) at activation c scales the same lid's other rotations by 1 - c and its
  // shell nodes' forces by 1 - c x hold; `hold`, when given, receives c x hold per vertex (for
  // SpringNetwork::relax), all zeros when no lid closes.
  void displacements(const std::vector<float>& a, const std::vector<glm::vec3>& rest,
                     std::vector<glm::vec3>& anchor, std::vector<glm::vec3>& force,
                     std::vector<float>* hold = nullptr) const;
  // Jaw opening angle (radians) for the activations (sum over muscles that drive the jaw).
  float jaw_angle(const std::vector<float>& a) const;
  // Every vertex some muscle can move.
  std::vector<bool> influenced() const;
};

// Splits a closed ring at two corner positions (indices into `ring`) into the two paths from
// corner a to corner b and pairs their i-th vertices: (upper position, lower position), the path
// with the higher mean y being upper — judged on `judge` (a concentric ring with the same spoke
// count, whose halves are far apart; the ring itself when empty). Used for lid margins and the lip
// line (topological, so mirror-symmetric meshes give mirror-symmetric pairs). Throws
// std::invalid_argument when the two paths differ in length or a corner is out of range.
std::vector<std::pair<int, int>> ring_upper_lower_pairs(const std::vector<int>& ring, int corner_a, int corner_b,
                                                        const std::vector<glm::vec3>& points,
                                                        const std::vector<int>& judge = {});
// Position of vertex v in ring; -1 when absent.
int ring_position(const std::vector<int>& ring, int v);

struct MuscleFiles {
  std::filesystem::path muscles, au_table, links;
};
// The shipped tables under data_dir()/tables.
MuscleFiles default_muscle_files();

// Throws InputError(file, line, what) for malformed lines, unknown landmarks, loops, muscles,
// types or keys, impossible values, and a component whose field reaches no skin vertex.
MuscleSystem load_muscle_system(const surface::HeadModel& head, const MuscleFiles& files = default_muscle_files());
MuscleSystem parse_muscle_system(const surface::HeadModel& head, const std::string& muscles_text,
                                 const std::string& au_text, const std::string& links_text,
                                 const std::string& muscles_file = "muscles.tsv",
                                 const std::string& au_file = "au_muscles.tsv",
                                 const std::string& links_file = "muscle_links.tsv");

}  // namespace mien::anim
