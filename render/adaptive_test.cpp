// Adaptive sampling to a noise target (render/renderer.h) and the spp AOV.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "render/cryptomatte.h"
#include "render/film.h"
#include "render/lights.h"
#include "render/materials.h"
#include "render/renderer.h"
#include "render/test_shapes.h"

namespace mien::render {
namespace {

Scene head_scene() {
  Scene s;
  load_default_materials(&s);
  s.meshes = testing::head_blob(0.f, 0.f, 60, 90);
  s.lights = studio_rig({0.f, 0.f, 0.f}, 230.f);
  s.camera = default_portrait_camera({0.f, 0.f, 0.f}, 230.f);
  s.brows_as_curves = false;
  return s;
}

RenderSettings adaptive(int size, float threshold, int min_spp, int max_spp) {
  RenderSettings rs;
  rs.width = rs.height = size;
  rs.noise_threshold = threshold;
  rs.min_spp = min_spp;
  rs.spp = max_spp;
  rs.seed = 3;
  return rs;
}

TEST(Adaptive, FramesAreBitIdenticalAtAnyThreadCount) {
  const Scene s = head_scene();
  RenderSettings rs = adaptive(36, 0.08f, 8, 64);
  rs.threads = 1;
  const Image one = render_frame(s, rs);
  rs.threads = 2;
  const Image two = render_frame(s, rs);
  rs.threads = 0;
  const Image all = render_frame(s, rs);
  ASSERT_EQ(one.layers.size(), two.layers.size());
  for (size_t l = 0; l < one.layers.size(); ++l) {
    EXPECT_EQ(one.layers[l].pixels, two.layers[l].pixels) << one.layers[l].name;
    EXPECT_EQ(one.layers[l].pixels, all.layers[l].pixels) << one.layers[l].name;
  }
  // The pixels really did take different counts (else this tests fixed sampling).
  const auto& spp = one.find("spp")->pixels;
  EXPECT_LT(*std::min_element(spp.begin(), spp.end()), *std::max_element(spp.begin(), spp.end()));
}

TEST(Adaptive, ConvergedPixelsStopEarly) {
  // The studio dome seen directly has no noise at all: those pixels stop at min_spp, while the
  // lit skin takes more, up to the cap where it is hardest. Measured on the spp AOV.
  const Scene s = head_scene();
  const RenderSettings rs = adaptive(40, 0.05f, 8, 256);
  const Image img = render_frame(s, rs);
  const ImageLayer* spp = img.find("spp");
  const ImageLayer* beauty = img.find("beauty");
  ASSERT_TRUE(spp);
  ASSERT_EQ(spp->channels, std::vector<std::string>{"spp"});
  double face = 0, background = 0;
  int nf = 0, nb = 0;
  float most = 0;
  for (size_t i = 0; i < spp->pixels.size(); ++i) {
    const float n = spp->pixels[i];
    EXPECT_GE(n, 8.f);
    EXPECT_LE(n, 256.f);
    most = std::max(most, n);
    if (beauty->pixels[i * 4 + 3] == 0.f) {
      background += n;
      ++nb;
    } else if (beauty->pixels[i * 4 + 3] == 1.f) {
      face += n;
      ++nf;
    }
  }
  ASSERT_GT(nb, 100);
  ASSERT_GT(nf, 100);
  // Background pixels away from the silhouette see only the dome: exactly min_spp (their 3x3
  // window may touch the face, so compare the mean with some slack).
  EXPECT_LT(background / nb, 12.0);
  EXPECT_GT(face / nf, 3.0 * background / nb);
  EXPECT_GT(most, 64.f);
  // The metadata records the target.
  EXPECT_EQ(img.metadata.at(meta::kNoiseThreshold), "0.05");
  EXPECT_EQ(img.metadata.at(meta::kMinSamples), "8");
  EXPECT_EQ(img.metadata.at(meta::kSamples), "256");
  EXPECT_TRUE(img.metadata.count(meta::kMeanSamples));
  // A fixed-count frame has no threshold and every pixel at spp.
  RenderSettings fixed = rs;
  fixed.noise_threshold = 0.f;
  fixed.spp = 4;
  fixed.width = fixed.height = 16;
  const Image f = render_frame(s, fixed);
  EXPECT_FALSE(f.metadata.count(meta::kNoiseThreshold));
  for (float n : f.find("spp")->pixels) EXPECT_EQ(n, 4.f);
}

TEST(Adaptive, MeanMatchesAHighSppReference) {
  // Stopping a pixel when its own estimate looks converged could bias it (pixels whose samples
  // happen to agree stop first); with the 3x3 pooling and min_spp the bias must stay far below
  // the threshold. The frame mean (over the face) of an adaptive frame at threshold 0.05 is
  // compared with a fixed 512-spp reference.
  const Scene s = head_scene();
  const Image a = render_frame(s, adaptive(28, 0.05f, 16, 512));
  RenderSettings ref = adaptive(28, 0.f, 16, 512);
  ref.seed = 11;  // independent of the adaptive frame's samples
  const Image r = render_frame(s, ref);
  const auto& pa = a.find("beauty")->pixels;
  const auto& pr = r.find("beauty")->pixels;
  double sa[3] = {0, 0, 0}, sr[3] = {0, 0, 0};
  for (size_t i = 0; i < pa.size() / 4; ++i)
    for (int c = 0; c < 3; ++c) {
      sa[c] += pa[i * 4 + static_cast<size_t>(c)];
      sr[c] += pr[i * 4 + static_cast<size_t>(c)];
    }
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(sa[c] / sr[c], 1.0, 0.01) << "channel " << c;
  // And per pixel: the adaptive frame's relative error against the reference is near the target
  // on average over the covered pixels (the reference's own noise, ~0.66/sqrt(512) = 0.03,
  // adds in quadrature).
  double rel = 0;
  int n = 0;
  for (size_t i = 0; i < pa.size() / 4; ++i) {
    if (pr[i * 4 + 3] < 1.f) continue;
    double d = 0, m = 0;
    for (int c = 0; c < 3; ++c) {
      d += std::abs(pa[i * 4 + static_cast<size_t>(c)] - pr[i * 4 + static_cast<size_t>(c)]);
      m += pr[i * 4 + static_cast<size_t>(c)];
    }
    rel += d / std::max(m, 0.06);
    ++n;
  }
  ASSERT_GT(n, 50);
  EXPECT_LT(rel / n, 0.12);
}

// Each pixel of an adaptive head frame with its variance layer: samples taken, coverage, level
// (mean of R, G, B) and one sample's variance (mean over R, G, B).
struct StoppedPixel {
  float spp, alpha;
  double level, var;
};
std::vector<StoppedPixel> stopped_pixels(float threshold, int min_spp, int max_spp) {
  RenderSettings rs = adaptive(40, threshold, min_spp, max_spp);
  rs.variance_layer = true;
  const Image img = render_frame(head_scene(), rs);
  const auto& spp = img.find("spp")->pixels;
  const auto& var = img.find("variance")->pixels;
  const auto& beauty = img.find("beauty")->pixels;
  std::vector<StoppedPixel> out;
  for (size_t i = 0; i < spp.size(); ++i) {
    StoppedPixel p{spp[i], beauty[i * 4 + 3], 0.0, 0.0};
    for (size_t c = 0; c < 3; ++c) {
      p.level += beauty[i * 4 + c] / 3.0;
      p.var += var[i * 3 + c] / 3.0;
    }
    out.push_back(p);
  }
  return out;
}

TEST(Adaptive, EveryPixelStopsOnItsOwnErrorToo) {
  // A pixel stops only when both its own estimate and its 3x3 window's are below T (or at the
  // cap): read back from the variance layer (the same sample variance the test uses), each
  // pixel's own error sqrt(mean_c s_c^2 / n / error_norm2(level)) is below T. The window
  // mean alone let a noisy pixel beside quiet ones (the skin's edge against the dome) stop with
  // up to 3 T, and the frame must have such pixels for this to test anything.
  int tested = 0, edge = 0;
  double worst = 0;
  for (const StoppedPixel& p : stopped_pixels(0.06f, 8, 256)) {
    if (p.spp >= 256.f) continue;
    // The beauty layer is half: its level differs from the renderer's double sums by ~1e-3.
    worst = std::max(worst, std::sqrt(p.var / p.spp / error_norm2(p.level)));
    ++tested;
    edge += p.alpha > 0.f && p.alpha < 1.f;
  }
  ASSERT_GT(tested, 1000);
  ASSERT_GT(edge, 20);
  EXPECT_LT(worst, 0.06 * 1.01);
}

TEST(Adaptive, ErrorIsWeightedLikeTheDisplay) {
  // T is the relative error at middle grey; the allowed relative error grows as 1/sqrt(level)
  // below it and shrinks above (the display encodes scene light close to a square root), down to
  // the black level, below which every pixel counts as black.
  auto relative = [](double level) { return std::sqrt(error_norm2(level)) / level; };
  EXPECT_NEAR(relative(kMiddleGrey), 1.0, 1e-12);
  EXPECT_NEAR(relative(kMiddleGrey / 4), 2.0, 1e-12);
  EXPECT_NEAR(relative(kMiddleGrey * 4), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(error_norm2(kBlackLevel / 10), error_norm2(kBlackLevel));
  EXPECT_DOUBLE_EQ(error_norm2(0.0), error_norm2(kBlackLevel));
}

TEST(Adaptive, DarkPixelsStopAtAHigherRelativeErrorThanBrightOnes) {
  // On the head frame, the stopped pixels' relative errors follow the display weighting: the
  // darker half of the covered pixels (below middle grey) stops at a larger relative error than
  // the brighter half, by about the square root of their levels' ratio; relative error (the
  // former measure) would stop both at about T.
  double rel[2] = {0, 0}, lev[2] = {0, 0};
  int count[2] = {0, 0};
  for (const StoppedPixel& p : stopped_pixels(0.06f, 8, 1024)) {
    if (p.spp >= 1024.f || p.spp <= 8.f || p.alpha < 1.f || p.level < 2 * kBlackLevel) continue;
    const int k = p.level < kMiddleGrey ? 0 : 1;
    rel[k] += std::sqrt(p.var / p.spp) / p.level;
    lev[k] += p.level;
    ++count[k];
  }
  ASSERT_GT(count[0], 100);
  ASSERT_GT(count[1], 100);
  const double dark = rel[0] / count[0], bright = rel[1] / count[1];
  const double expected = std::sqrt((lev[1] / count[1]) / (lev[0] / count[0]));
  EXPECT_GT(dark / bright, 1.0 + 0.5 * (expected - 1.0)) << "dark " << dark << " bright " << bright;
  EXPECT_LT(dark / bright, 1.0 + 1.5 * (expected - 1.0)) << "dark " << dark << " bright " << bright;
}

TEST(Adaptive, VarianceLayerPredictsTheSpreadBetweenSeeds) {
  // The variance layer is each pixel's unbiased sample variance of one sample: two fixed frames
  // at n samples and different seeds would differ per pixel by 2 var / n on average if the
  // samples were independent (the basis of the error measure of `mien bench render --final`,
  // render/bench.h). Owen-scrambled Sobol samples stratify, so the spread is lower, never much
  // higher (measured: 0.56 of it at 32 spp). Off by default.
  const Scene s = head_scene();
  RenderSettings rs = adaptive(32, 0.f, 16, 32);
  EXPECT_FALSE(render_frame(s, rs).find("variance"));
  rs.variance_layer = true;
  const Image a = render_frame(s, rs);
  rs.seed = 77;
  const Image b = render_frame(s, rs);
  const auto& pa = a.find("beauty")->pixels;
  const auto& pb = b.find("beauty")->pixels;
  const auto& va = a.find("variance")->pixels;
  const auto& vb = b.find("variance")->pixels;
  double d2 = 0, predicted = 0;
  for (size_t i = 0; i < pa.size() / 4; ++i)
    for (size_t c = 0; c < 3; ++c) {
      const double d = static_cast<double>(pa[i * 4 + c]) - pb[i * 4 + c];
      d2 += d * d;
      predicted += (static_cast<double>(va[i * 3 + c]) + vb[i * 3 + c]) / 32.0;
    }
  ASSERT_GT(predicted, 0.0);
  EXPECT_LT(d2 / predicted, 1.1);
  EXPECT_GT(d2 / predicted, 0.3);
}

TEST(Fireflies, NoOutlierPixelInASkinFrame) {
  // The head under the studio rig, its shadowed side included, at 64 spp (no clamp anywhere):
  // no skin pixel's channel may exceed the median of its 3x3 neighbourhood by more than 1.0 times
  // (median + 0.05). A single walk of weight 27 (what per-step guiding mixing gave, see
  // RandomWalk.ShadowedTransportHasNoHeavyTail) lit by the key light adds about 2 to a 64-spp
  // pixel of skin at 0.3.
  Scene s = head_scene();
  s.camera = default_portrait_camera({0.f, 0.f, 0.f}, 200.f);
  RenderSettings rs;
  rs.width = rs.height = 48;
  rs.spp = 64;
  rs.seed = 5;
  const Image img = render_frame(s, rs);
  const auto& px = img.find("beauty")->pixels;
  const auto& crypto = img.find("CryptoObject00")->pixels;
  const float skin = cryptomatte_id("skin");
  const int w = rs.width, h = rs.height;
  // Skin pixels whose whole 3x3 neighbourhood is skin (not the eyes' catchlights or the
  // silhouette, where a sharp step is the picture).
  auto all_skin = [&](int x, int y) {
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const size_t i = static_cast<size_t>((y + dy) * w + x + dx) * 4;
        if (crypto[i] != skin || crypto[i + 1] < 1.f) return false;
      }
    return true;
  };
  float worst = 0.f;
  int tested = 0;
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x)
      for (int c = 0; c < 3; ++c) {
        if (!all_skin(x, y)) continue;
        tested += c == 0;
        float v[9];
        int k = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) v[k++] = px[static_cast<size_t>(((y + dy) * w + x + dx) * 4 + c)];
        std::nth_element(v, v + 4, v + 9);
        const float centre = px[static_cast<size_t>((y * w + x) * 4 + c)];
        const float excess = (centre - v[4]) / (v[4] + 0.05f);
        if (excess > worst) std::printf("  pixel %d %d channel %d: %g over median %g\n", x, y, c, centre, v[4]);
        worst = std::max(worst, excess);
      }
  ASSERT_GT(tested, 400);
  EXPECT_LT(worst, 1.0f);
}

TEST(Adaptive, RejectsImpossibleSettings) {
  const Scene s = head_scene();
  RenderSettings rs = adaptive(8, -0.1f, 8, 64);
  EXPECT_THROW(render_frame(s, rs), InputError);
  rs = adaptive(8, 0.05f, 0, 64);
  EXPECT_THROW(render_frame(s, rs), InputError);
}

}  // namespace
}  // namespace mien::render
