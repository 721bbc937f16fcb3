#pragma once
// The left/right naming of mirrored landmarks, shared by the tables that name them (soft-tissue
// ageing, fine lines).
#include <string>

namespace mien {

// "eye_l.upper_lid" -> "eye_r.upper_lid", "brow_l.outer" -> "brow_r.outer", "jaw.angle_l" ->
// "jaw.angle_r"; "" when the name has no left marker ("_l" at the end or before a '.').
inline std::string right_twin(const std::string& name) {
  std::string r = name;
  for (size_t i = 0; i + 1 < r.size(); ++i)
    if (r[i] == '_' && r[i + 1] == 'l' && (i + 2 == r.size() || r[i + 2] == '.')) {
      r[i + 1] = 'r';
      return r;
    }
  return {};
}

}  // namespace mien
