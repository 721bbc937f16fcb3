#pragma once
// Test helpers shared by the stages' tests (header only; not linked into mien).
#include <functional>
#include <string>

#include "core/error.h"

namespace mien::testing {

// The message of the InputError that `f` throws, or "(no error)".
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace mien::testing
