// Reference-image checks: creation on request, pass/fail figures, failure artefacts.
#include "render/regression.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <optional>

#include "core/error.h"
#include "core/scoped_dir.h"
#include "render/film.h"

namespace fs = std::filesystem;
using namespace mien;
using namespace mien::render;

namespace {

struct ScopedUpdateEnv {
  std::optional<std::string> saved;
  explicit ScopedUpdateEnv(const char* value) {
    if (const char* v = std::getenv("MIEN_UPDATE_REFERENCES")) saved = v;
    if (value) ::setenv("MIEN_UPDATE_REFERENCES", value, 1);
    else ::unsetenv("MIEN_UPDATE_REFERENCES");
  }
  ~ScopedUpdateEnv() {
    if (saved) ::setenv("MIEN_UPDATE_REFERENCES", saved->c_str(), 1);
    else ::unsetenv("MIEN_UPDATE_REFERENCES");
  }
};

// A 50x40 frame: a lit gradient with a darker disc, like a head against a backdrop.
Image frame(float disc_brightness = 0.15f) {
  Image img;
  img.width = 50;
  img.height = 40;
  img.add_layer("beauty", {"R", "G", "B", "A"}, PixelType::Half);
  img.add_layer("Z", {"Z"}, PixelType::Float).pixels.assign(50 * 40, 3.f);
  auto& b = *img.find("beauty");  // after the last add_layer, which may reallocate the layers
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 50; ++x) {
      const size_t p = static_cast<size_t>(y) * 50 + x;
      const bool disc = (x - 25) * (x - 25) + (y - 20) * (y - 20) < 100;
      const float v = disc ? disc_brightness : 0.2f + 0.01f * x;
      b.pixels[p * 4 + 0] = v * 1.1f;
      b.pixels[p * 4 + 1] = v;
      b.pixels[p * 4 + 2] = v * 0.8f;
      b.pixels[p * 4 + 3] = 1.f;
    }
  return img;
}

Image perturbed(const Image& img, float amplitude) {
  Image out = img;
  auto& px = out.layers[0].pixels;
  for (size_t i = 0; i < px.size(); ++i)
    if (i % 4 != 3) px[i] += amplitude * std::sin(12.9898f * float(i));  // fine, deterministic
  return out;
}

}  // namespace

TEST(Regression, MissingReferenceIsAnErrorUnlessUpdating) {
  ScopedDir dir("regression_missing");
  const fs::path ref = dir.path / "neutral.exr";
  {
    ScopedUpdateEnv env(nullptr);
    try {
      check_against_reference(frame(), ref);
      ADD_FAILURE() << "missing reference accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(ref.string()), std::string::npos);
      EXPECT_NE(std::string(e.what()).find("MIEN_UPDATE_REFERENCES=1"), std::string::npos);
    }
  }
  {
    ScopedUpdateEnv env("1");
    const RegressionOutcome o = check_against_reference(frame(), ref);
    EXPECT_TRUE(o.passed);
    EXPECT_TRUE(o.reference_written);
    EXPECT_TRUE(exr_is_complete(ref));
  }
  ScopedUpdateEnv env(nullptr);
  const RegressionOutcome again = check_against_reference(frame(), ref);
  EXPECT_TRUE(again.passed) << again.message;
  EXPECT_FALSE(again.reference_written);
  EXPECT_EQ(again.diff.flip_mean, 0.0);
  EXPECT_EQ(again.diff.rmse, 0.0);  // the render is rounded to half like the stored reference
  EXPECT_EQ(again.fail_percent, 0.0);
}

TEST(Regression, SmallNoisePassesAndAVisibleChangeFailsWithArtefacts) {
  ScopedDir dir("regression_passfail");
  ScopedUpdateEnv env(nullptr);
  const fs::path ref = dir.path / "brows.exr";
  write_exr(ref, frame());
  const RegressionOutcome small = check_against_reference(perturbed(frame(), 0.002f), ref, {}, dir.path / "fail");
  EXPECT_TRUE(small.passed) << small.message;
  EXPECT_GT(small.diff.rmse, 0.0);
  EXPECT_TRUE(small.diff_path.empty());
  EXPECT_FALSE(fs::exists(dir.path / "fail"));

  const RegressionOutcome big = check_against_reference(frame(0.6f), ref, {}, dir.path / "fail");
  EXPECT_FALSE(big.passed) << big.message;
  EXPECT_GT(big.fail_percent, 10.0);
  EXPECT_NE(big.message.find("FAILED"), std::string::npos);
  EXPECT_TRUE(exr_is_complete(big.test_path));
  EXPECT_TRUE(exr_is_complete(big.diff_path));
  EXPECT_EQ(big.diff_path.parent_path(), dir.path / "fail");
  const Image diff = read_exr(big.diff_path);
  ASSERT_NE(diff.find("flip"), nullptr);
}

TEST(Regression, FailingPixelPercentageIsCounted) {
  ScopedDir dir("regression_percent");
  ScopedUpdateEnv env(nullptr);
  const fs::path ref = dir.path / "ref.exr";
  const Image base = frame();
  write_exr(ref, base);
  // Change exactly 40 of 2000 pixels (2 %) by 0.05 in G only.
  Image changed = quantise_like_exr(base);
  for (size_t p = 0; p < 2000; p += 50) changed.layers[0].pixels[p * 4 + 1] += 0.05f;
  RegressionTolerance tol;
  tol.max_flip_mean = 1.0;  // isolate the percentage criterion
  const RegressionOutcome o = check_against_reference(changed, ref, tol, dir.path);
  EXPECT_NEAR(o.fail_percent, 2.0, 1e-9);
  EXPECT_FALSE(o.passed);
  tol.max_fail_percent = 2.5;
  EXPECT_TRUE(check_against_reference(changed, ref, tol, dir.path).passed);
  tol.pixel_threshold = 0.06;
  tol.max_fail_percent = 0.0;
  EXPECT_TRUE(check_against_reference(changed, ref, tol, dir.path).passed);
}

TEST(Regression, UpdatingRewritesAStaleReference) {
  ScopedDir dir("regression_update");
  const fs::path ref = dir.path / "mouth.exr";
  write_exr(ref, frame());
  ScopedUpdateEnv env("1");
  const RegressionOutcome o = check_against_reference(frame(0.7f), ref);
  EXPECT_TRUE(o.passed);
  EXPECT_TRUE(o.reference_written);
  {
    ScopedUpdateEnv off(nullptr);
    EXPECT_TRUE(check_against_reference(frame(0.7f), ref).passed);
  }
  // A render that differs within the tolerance is rewritten too (a reference left near the
  // tolerance fails on another build), one that matches exactly is not.
  const RegressionOutcome same = check_against_reference(frame(0.7f), ref);
  EXPECT_TRUE(same.passed);
  EXPECT_FALSE(same.reference_written) << same.message;
  const Image near = perturbed(frame(0.7f), 0.002f);
  const RegressionOutcome small = check_against_reference(near, ref);
  EXPECT_TRUE(small.reference_written) << small.message;
  ScopedUpdateEnv off(nullptr);
  const RegressionOutcome after = check_against_reference(near, ref);
  EXPECT_TRUE(after.passed);
  EXPECT_EQ(after.diff.rmse, 0.0);
}

TEST(Regression, QuantisationMatchesHalfStorage) {
  Image img = frame();
  img.layers[0].pixels[0] = 0.1f;
  img.layers[0].pixels[1] = 1e6f;
  img.layers[1].pixels[0] = 0.1f;  // Z is float
  const Image q = quantise_like_exr(img);
  EXPECT_EQ(q.layers[0].pixels[0], 0.0999755859375f);
  EXPECT_EQ(q.layers[0].pixels[1], 65504.f);
  EXPECT_EQ(q.layers[1].pixels[0], 0.1f);
}
