#include "render/regression.h"

#include <Imath/half.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <system_error>

#include "core/error.h"
#include "render/film.h"

namespace fs = std::filesystem;

namespace mien::render {

namespace {

bool updating_references() {
  const char* v = std::getenv("MIEN_UPDATE_REFERENCES");
  return v && std::string(v) == "1";
}

int channel_index(const ImageLayer& layer, const std::string& name) {
  for (size_t i = 0; i < layer.channels.size(); ++i)
    if (layer.channels[i] == name) return static_cast<int>(i);
  return -1;
}

// Percentage of pixels where any channel of `layer` differs by more than `threshold`.
double fail_percent(const Image& a, const Image& b, const std::string& layer, double threshold) {
  const ImageLayer& la = *a.find(layer);
  const ImageLayer& lb = *b.find(layer);
  const size_t npix = static_cast<size_t>(a.width) * a.height, nc = la.channels.size();
  std::vector<int> map(nc);
  for (size_t c = 0; c < nc; ++c) map[c] = channel_index(lb, la.channels[c]);
  size_t failing = 0;
  for (size_t p = 0; p < npix; ++p)
    for (size_t c = 0; c < nc; ++c) {
      const float x = la.pixels[p * nc + c], y = lb.pixels[p * nc + map[c]];
      if (x == y || (std::isnan(x) && std::isnan(y))) continue;
      if (!(std::abs(double(x) - double(y)) <= threshold)) {
        ++failing;
        break;
      }
    }
  return 100.0 * double(failing) / double(npix);
}

}  // namespace

Image quantise_like_exr(const Image& image) {
  Image out = image;
  for (auto& layer : out.layers)
    if (layer.type == PixelType::Half)
      for (float& v : layer.pixels) {
        const float c = std::isfinite(v) ? std::clamp(v, -65504.f, 65504.f) : v;
        v = static_cast<float>(half(c));
      }
  return out;
}

RegressionOutcome check_against_reference(const Image& rendered, const fs::path& reference,
                                          const RegressionTolerance& tol, const fs::path& failure_dir) {
  RegressionOutcome out;
  std::error_code ec;
  if (!fs::exists(reference, ec)) {
    if (!updating_references())
      throw InputError(reference.string() + ": missing reference image (run with MIEN_UPDATE_REFERENCES=1 to create it)");
    write_exr(reference, rendered);
    out.passed = true;
    out.reference_written = true;
    out.message = "wrote reference " + reference.string();
    return out;
  }
  const Image ref = read_exr(reference);
  const Image test = quantise_like_exr(rendered);
  out.diff = diff_images(ref, test, DiffMetric::Flip, tol.max_flip_mean, nullptr, tol.layer);
  out.fail_percent = fail_percent(ref, test, tol.layer, tol.pixel_threshold);
  out.passed = out.diff.within && out.fail_percent <= tol.max_fail_percent;

  std::ostringstream msg;
  msg.precision(4);
  msg << reference.filename().string() << ": mean FLIP " << out.diff.flip_mean << " (max " << tol.max_flip_mean
      << "), RMSE " << out.diff.rmse << ", max |diff| " << out.diff.max_abs << ", " << out.fail_percent
      << "% of pixels over " << tol.pixel_threshold << " (max " << tol.max_fail_percent << "%)";

  // Updating rewrites every reference the render differs from at all, not only the failing ones:
  // after a deliberate change of look, a reference left standing because it still passed sits
  // near the tolerance, where another build's rounding (the sanitizer build's) tips it over.
  if (updating_references() && (!out.passed || out.diff.max_abs > 0.0 || out.fail_percent > 0.0)) {
    write_exr(reference, rendered);
    out.passed = true;
    out.reference_written = true;
    msg << "; reference rewritten";
  } else if (!out.passed) {
    // Never beside the reference (that folder is in the repository): the temp folder by default.
    const fs::path dir = failure_dir.empty() ? fs::temp_directory_path() / "mien-regression" : failure_dir;
    const std::string stem = reference.stem().string();
    out.test_path = dir / (stem + ".test.exr");
    out.diff_path = dir / (stem + ".diff.exr");
    Image diff;
    diff_images(ref, test, DiffMetric::Flip, tol.max_flip_mean, &diff, tol.layer);
    write_exr(out.test_path, rendered);
    write_exr(out.diff_path, diff);
    msg << "; FAILED, see " << out.test_path.string() << " and " << out.diff_path.string();
  }
  out.message = msg.str();
  return out;
}

}  // namespace mien::render
