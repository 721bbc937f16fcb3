#include "scenes/head_sculpt.h"

#include <map>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/files.h"
#include "core/lines.h"

namespace mien::scenes {

namespace {

struct Key {
  float HeadSculpt::*field;
  float lo, hi;
};

const std::map<std::string, Key>& scalar_keys() {
  static const std::map<std::string, Key> keys{
      {"arch_radius", {&HeadSculpt::arch_radius, 15.f, 200.f}},
      {"muzzle_blend", {&HeadSculpt::muzzle_blend, 1.f, 30.f}},
      {"upper_lip_height", {&HeadSculpt::upper_lip_height, 1.f, 12.f}},
      {"upper_lip_depth", {&HeadSculpt::upper_lip_depth, 1.f, 20.f}},
      {"upper_lip_forward", {&HeadSculpt::upper_lip_forward, 0.f, 15.f}},
      {"lower_lip_height", {&HeadSculpt::lower_lip_height, 1.f, 12.f}},
      {"lower_lip_depth", {&HeadSculpt::lower_lip_depth, 1.f, 20.f}},
      {"lower_lip_forward", {&HeadSculpt::lower_lip_forward, 0.f, 15.f}},
      {"cupid_bow", {&HeadSculpt::cupid_bow, 0.f, 4.f}},
      {"upper_lip_lean", {&HeadSculpt::upper_lip_lean, 0.f, 2.f}},
      {"white_roll", {&HeadSculpt::white_roll, 0.f, 2.f}},
      {"commissure_tuck", {&HeadSculpt::commissure_tuck, 0.f, 4.f}},
      {"philtrum_depth", {&HeadSculpt::philtrum_depth, 0.f, 4.f}},
      {"jaw_taper", {&HeadSculpt::jaw_taper, 0.2f, 1.f}},
      {"cheek_hollow", {&HeadSculpt::cheek_hollow, 0.f, 15.f}},
      {"neck_flare", {&HeadSculpt::neck_flare, 0.f, 40.f}},
      {"neck_rise", {&HeadSculpt::neck_rise, 0.f, 120.f}},
      {"nape_depth", {&HeadSculpt::nape_depth, 0.f, 40.f}},
      {"neck_fade", {&HeadSculpt::neck_fade, -30.f, 30.f}},
      {"cheekbone_blend", {&HeadSculpt::cheekbone_blend, 2.f, 30.f}},
      {"cheekbone_depth", {&HeadSculpt::cheekbone_depth, 5.f, 30.f}},
      {"lid_cage_upper", {&HeadSculpt::lid_cage_upper, -2.f, 5.f}},
      {"lid_cage_lower", {&HeadSculpt::lid_cage_lower, -2.f, 5.f}},
      {"lid_thickness", {&HeadSculpt::lid_thickness, 0.5f, 4.f}},
      {"lid_crease_depth", {&HeadSculpt::lid_crease_depth, 0.f, 3.f}},
      {"eye_forward", {&HeadSculpt::eye_forward, -3.f, 4.f}},
      {"brow_depth", {&HeadSculpt::brow_depth, 4.f, 16.f}},
      {"brow_arch", {&HeadSculpt::brow_arch, 0.f, 8.f}},
      {"brow_height", {&HeadSculpt::brow_height, 4.f, 20.f}},
      {"brow_thickness", {&HeadSculpt::brow_thickness, 1.f, 8.f}},
      {"cheek_fullness", {&HeadSculpt::cheek_fullness, 0.f, 30.f}},
      {"infraorbital_fill", {&HeadSculpt::infraorbital_fill, 0.f, 15.f}},
      {"brow_tail_rise", {&HeadSculpt::brow_tail_rise, -3.f, 6.f}},
      {"vestibule_depth", {&HeadSculpt::vestibule_depth, 2.f, 15.f}},
      {"nostril_axis", {&HeadSculpt::nostril_axis, 10.f, 80.f}},
      {"nostril_taper", {&HeadSculpt::nostril_taper, 0.f, 0.8f}},
      {"alar_crease_depth", {&HeadSculpt::alar_crease_depth, 0.f, 4.f}},
      {"supra_alar_depth", {&HeadSculpt::supra_alar_depth, 0.f, 3.f}},
      {"alar_cage", {&HeadSculpt::alar_cage, 0.f, 3.f}},
      {"subnasale_fill", {&HeadSculpt::subnasale_fill, -5.f, 8.f}},
      {"nostril_cage", {&HeadSculpt::nostril_cage, 0.f, 3.f}},
      {"nostril_ratio", {&HeadSculpt::nostril_ratio, 1.f, 3.f}},
      {"glabella_height", {&HeadSculpt::glabella_height, 0.f, 25.f}},
      {"cranium_breadth_offset", {&HeadSculpt::cranium_breadth_offset, -15.f, 15.f}},
      {"jaw_back", {&HeadSculpt::jaw_back, -60.f, 30.f}},
      {"jaw_square", {&HeadSculpt::jaw_square, 2.f, 6.f}},
      {"ear_top", {&HeadSculpt::ear_top, -20.f, 20.f}},
      {"ear_z", {&HeadSculpt::ear_z, -40.f, 20.f}},
      {"ear_tilt", {&HeadSculpt::ear_tilt, -10.f, 40.f}},
      {"ear_protrusion", {&HeadSculpt::ear_protrusion, 5.f, 35.f}},
  };
  return keys;
}

}  // namespace

HeadSculpt parse_sculpt(const std::string& text, const std::string& file) {
  HeadSculpt s;
  s.source = file;
  std::set<std::string> seen;
  LineReader in(text, file);
  for (Line line; in.next(line);) {
    const Token& key = line.next("key");
    if (key.text == "profile") {
      const float u = line.real("profile u", -1e6f, 1e6f);
      const size_t dz_at = line.position();  // (its token, once read)
      const float dz = line.real("profile dz", -80.f, 40.f);
      const float arch = line.real("profile arch", 5.f, 100.f);
      line.end();
      if (!s.profile.empty() && !(u > s.profile.back().u)) line.fail(line[1], "profile u must increase");
      if (dz == -80.f || dz == 40.f) line.fail(line[dz_at], "profile dz must be -80..40 mm (exclusive)");
      if (arch == 5.f || arch == 100.f) line.fail(line[3], "profile arch must be 5..100 mm (exclusive)");
      s.profile.push_back({u, dz, arch});
      continue;
    }
    const auto it = scalar_keys().find(key.text);
    if (it == scalar_keys().end()) line.fail(key, "unknown sculpt key '" + key.text + "'");
    if (!seen.insert(key.text).second) line.fail(key, "'" + key.text + "' given twice");
    s.*(it->second.field) = line.real(key.text, it->second.lo, it->second.hi);
    line.end();
  }
  for (const auto& [key, k] : scalar_keys())
    if (!seen.count(key)) throw InputError(file, 0, "sculpt table has no '" + key + "'");
  if (s.profile.size() < 3) throw InputError(file, 0, "sculpt table needs at least three profile rows");
  return s;
}

HeadSculpt load_sculpt(const std::filesystem::path& path) { return parse_sculpt(read_text_file(path), path.string()); }

}  // namespace mien::scenes
