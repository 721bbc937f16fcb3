# Shared by scripts/test and scripts/fuzz: the one instrumented build, in $MIEN_SANITIZE_BUILD_DIR
# (default: build-sanitize/). clang, AddressSanitizer + UndefinedBehaviorSanitizer and libFuzzer's
# coverage (-DMIEN_FUZZ=ON) on everything: scripts/test runs the suite in it, scripts/fuzz the
# parsers, one compile of the libraries for both. -O1 -g1: quick to build, fast enough to run, line
# numbers in reports; asserts stay on (no -DNDEBUG). ccache when present (CMakeLists.txt).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
san_dir="${MIEN_SANITIZE_BUILD_DIR:-$root/build-sanitize}"
export CCACHE_BASEDIR="$root"

# sanitized_build [TARGET...]: configure, then build TARGETs (default: all).
sanitized_build() {
  cmake -S "$root" -B "$san_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g1" \
        -DCMAKE_CXX_COMPILER=clang++ -DMIEN_FUZZ=ON >/dev/null
  if [ $# -gt 0 ]; then
    cmake --build "$san_dir" -j "$(nproc)" --target "$@"
  else
    cmake --build "$san_dir" -j "$(nproc)"
  fi
}
