#pragma once
// Regression: checks a fresh render against a reference EXR kept in the repository. In: the
// rendered Image, the reference file's path, a tolerance and a folder for failure artefacts.
// Out: pass/fail with the figures (mean FLIP, RMSE, percentage of failing pixels) and a one-line
// message; on failure the test image and the difference image are written next to each other in
// `failure_dir` (default: <temp>/mien-regression, never beside the reference) so a person can look. Setting $MIEN_UPDATE_REFERENCES=1 (re)writes the reference instead,
// whenever the render differs from it at all (within the tolerance too; an identical one is left).
#include <filesystem>
#include <string>

#include "render/diff.h"
#include "render/image.h"

namespace mien::render {

// Defaults follow what peers use for path-traced regression frames (Blender's
// `idiff -fail 0.016 -failpercent 1`) plus a perceptual bound on the mean FLIP.
struct RegressionTolerance {
  double max_flip_mean = 0.02;     // mean LDR-FLIP of the compared layer's R G B
  double pixel_threshold = 0.016;  // a pixel fails when any channel differs by more than this
  double max_fail_percent = 1.0;   // ... and at most this percentage of pixels may fail
  std::string layer = "beauty";
};

struct RegressionOutcome {
  bool passed = false;
  bool reference_written = false;  // $MIEN_UPDATE_REFERENCES=1 wrote the reference
  DiffResult diff;                 // figures of the comparison (metric = FLIP)
  double fail_percent = 0.0;       // % of pixels with a channel over pixel_threshold
  std::string message;             // one line with every figure, for test output
  std::filesystem::path test_path, diff_path;  // written on failure (empty otherwise)
};

// The rendered Image's Half layers are rounded to half first, as they would be on disk.
// Throws InputError naming the reference when it is missing (and updating is off) or unreadable,
// and the InputErrors of diff_images for size or channel mismatches.
RegressionOutcome check_against_reference(const Image& rendered,
                                          const std::filesystem::path& reference,
                                          const RegressionTolerance& tolerance = {},
                                          const std::filesystem::path& failure_dir = {});

// Half layers rounded to half precision (float layers untouched).
Image quantise_like_exr(const Image& image);

}  // namespace mien::render
