#include "render/bench.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "render/lights.h"
#include "render/materials.h"
#include "render/studio.h"
#include "render/test_shapes.h"

namespace mien::render {
namespace {

// A small blob head under the studio rig, framed by the portrait camera.
Scene blob_scene() {
  Scene s;
  load_default_materials(&s);
  s.meshes = testing::head_blob(0.f, 0.f, 40, 60);
  s.lights = studio_rig({0.f, 0.f, 0.f}, 230.f);
  s.camera = default_portrait_camera({0.f, 0.f, 0.f}, 230.f);
  return s;
}

// Checks the benchmark's bookkeeping (no timing is asserted).
TEST(Bench, ReportsBothThroughputsAndMemory) {
  Scene s = blob_scene();
  RenderSettings rs;
  rs.width = rs.height = 16;
  rs.spp = 2;
  const RenderBench b = bench_render(s, rs);
  EXPECT_GT(b.renderer_rays, 16u * 16u * 2u);  // at least the camera rays
  EXPECT_GE(b.raw_rays, 1u << 20);
  EXPECT_GT(b.renderer_rays_per_s, 0.0);
  EXPECT_GT(b.embree_raw_rays_per_s, 0.0);
  EXPECT_NEAR(b.ratio, b.renderer_rays_per_s / b.embree_raw_rays_per_s, 1e-9);
  EXPECT_GT(b.peak_rss_bytes, 1u << 20);
  EXPECT_GT(b.triangles, 1000u);
}

// The adaptive-against-fixed benchmark's bookkeeping on a tiny frame (no timing is asserted):
// the fixed count reaches the adaptive frame's quantile error (rounded up), and the model's
// figures lie within the frames' sample counts.
TEST(Bench, FinalFindsTheFixedCountOfEqualError) {
  Scene s = blob_scene();
  s.brows_as_curves = false;
  RenderSettings rs;
  rs.width = rs.height = 24;
  rs.noise_threshold = 0.1f;
  rs.min_spp = 8;
  rs.spp = 128;
  const FinalBench b = bench_final(s, rs, 8);
  EXPECT_GE(b.adaptive_mean_spp, 8.0);
  EXPECT_LE(b.adaptive_mean_spp, 128.0);
  EXPECT_GT(b.q_error_adaptive, 0.0);
  EXPECT_LE(b.q_error_fixed, b.q_error_adaptive * (1 + 1e-9));
  EXPECT_GT(b.q_error_fixed, b.q_error_adaptive * std::sqrt(b.fixed_spp > 1 ? (b.fixed_spp - 1.0) / b.fixed_spp : 0.0) * (1 - 1e-9));
  EXPECT_GE(b.oracle_mean_spp, 8.0);
  EXPECT_LE(b.oracle_mean_spp, 128.0);
  EXPECT_GE(b.frac_over2, b.frac_over2_uncapped);
  // The blob covers part of the frame. Leaving out the background, whose errors are all below the
  // quantile, raises the quantile's error. (The subject's fixed count may come out above or below
  // the frame's: both the quantile of the per-sample variances and that of the adaptive errors
  // rise; on this frame it has been 121 against 102 spp, and 91 against 106 in a sanitizer build.)
  EXPECT_GT(b.subject_fraction, 0.1);
  EXPECT_LT(b.subject_fraction, 0.9);
  EXPECT_EQ(b.subject.q, b.quantile);
  EXPECT_GE(b.subject.error_adaptive, b.q_error_adaptive);
  // Every pixel's count lies in min_spp .. spp, so a fixed count of equal quantile error does too
  // (Q(s2 / n) is between Q(s2) / spp and Q(s2) / min_spp), over the frame and over the subject.
  for (int n : {b.fixed_spp, b.subject.fixed_spp}) {
    EXPECT_GE(n, rs.min_spp);
    EXPECT_LE(n, rs.spp);
  }
  // The measured error of a pilot, from (P1 - P2)^2, is in the model's measure (the mean over
  // R, G, B of each channel's error): near the model's mean(s2) / pilot_spp, below it by what
  // the Owen-scrambled Sobol samples gain over independent ones. (Summed over the channels
  // instead, as an earlier version did, it came out about 3x the model; on this frame it is 1.01.)
  EXPECT_GT(b.rel_mse_pilot, 0.0);
  EXPECT_LT(b.rel_mse_pilot, 1.3 * b.rel_mse_pilot_model);
  EXPECT_GT(b.rel_mse_pilot, 0.2 * b.rel_mse_pilot_model);
  // The subject's errors over T and over the adaptive frame's own estimate at the stop: a pixel
  // stops once its estimate is below T, so the median error sits near T, and both spreads are
  // quantiles (0.95 above the median).
  EXPECT_GT(b.subject_error_over_t_median, 0.3);
  EXPECT_LT(b.subject_error_over_t_median, 1.5);
  EXPECT_GE(b.subject_error_over_t_q95, b.subject_error_over_t_median);
  EXPECT_GT(b.stop_estimate_ratio_median, 0.5);
  EXPECT_LT(b.stop_estimate_ratio_median, 2.0);
  EXPECT_GE(b.stop_estimate_ratio_q95, b.stop_estimate_ratio_median);
  EXPECT_GT(b.adaptive_cpu_seconds, 0.0);
  EXPECT_GT(b.fixed_cpu_seconds, 0.0);
  EXPECT_TRUE(b.fixed_rendered);
  EXPECT_GT(b.rel_mse_fixed, 0.0);
  EXPECT_GT(b.fixed_cpu_seconds_from_pilots, 0.0);
  EXPECT_GE(b.fixed_seconds_from_pilots, b.pilot_build_seconds);

  // Without the fixed render, the fixed side is the pilots' per-sample cost times the same count
  // (the frames are deterministic, so the count is the same).
  std::vector<std::string> kept;
  const FinalBench p = bench_final(s, rs, 8, {}, false, [&](const std::string& name, const Image& frame) {
    kept.push_back(name);
    EXPECT_EQ(frame.width, rs.width);
    EXPECT_NE(frame.find("variance"), nullptr) << name;  // the pilots' and the adaptive frame's
  });
  EXPECT_EQ(kept, (std::vector<std::string>{"pilot1", "pilot2", "adaptive"}));
  EXPECT_FALSE(p.fixed_rendered);
  EXPECT_EQ(p.fixed_spp, b.fixed_spp);
  EXPECT_EQ(p.rel_mse_fixed, 0.0);
  EXPECT_EQ(p.fixed_seconds, p.fixed_seconds_from_pilots);
  EXPECT_EQ(p.fixed_cpu_seconds, p.fixed_cpu_seconds_from_pilots);
  EXPECT_DOUBLE_EQ(p.fixed_cpu_seconds, p.pilot_cpu_seconds * p.fixed_spp / 8.0);
  EXPECT_GT(p.cpu_ratio, 0.0);
}

TEST(Studio, FramesTheHeadWithTheDefaultRig) {
  const Scene s = studio_scene(testing::head_blob(0.f, 0.f, 40, 60), {{"nose.tip", {0.f, 2.f, 118.f}}}, 16.f / 9.f);
  EXPECT_EQ(s.lights.size(), 3u);
  EXPECT_EQ(s.materials[static_cast<size_t>(surface::Part::Skin)].kind, Material::Kind::Subsurface);
  EXPECT_GT(s.camera.position.z, 500.f);  // in front of the face
  EXPECT_NEAR(s.camera.target.y, 0.f, 5.f);
  EXPECT_EQ(s.landmarks.at("nose.tip").z, 118.f);
  EXPECT_THROW(studio_scene({}), std::invalid_argument);
}

}  // namespace
}  // namespace mien::render
