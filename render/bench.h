#pragma once
// Benchmark: in one run, the renderer's rays per second on a scene (closest-hit, shadow and
// subsurface rays, over the tile render only) and Embree's raw incoherent rtcIntersect1
// throughput on the same geometry (random origins in the bounds, uniform random directions,
// same thread count), their ratio, and the process's peak resident memory. Prints nothing;
// `mien bench render` formats it.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "render/image.h"
#include "render/scene.h"

namespace mien::render {

struct RenderBench {
  double renderer_rays_per_s = 0, embree_raw_rays_per_s = 0, ratio = 0;
  size_t peak_rss_bytes = 0;
  std::uint64_t renderer_rays = 0, raw_rays = 0;
  double render_seconds = 0, raw_seconds = 0, build_seconds = 0;
  size_t triangles = 0;
};

RenderBench bench_render(const Scene& scene, const RenderSettings& settings);

// Adaptive against fixed sampling at equal error, in one run. The noise target is a per-pixel
// bound (every pixel's standard error, weighted like the display, below T: render/renderer.h's
// error_norm2), so "the same error"
// is the same per-pixel error at the same quantile over the pixels: the fixed count whose
// q-quantile (default 0.99) pixel error equals the adaptive frame's. Estimated without a
// reference, from independent renders (different seeds):
//   1. two fixed "pilot" frames P1, P2 at `pilot_spp` give each pixel's variance per sample in
//      the target's measure, s2_i = mean_c Var_c / error_norm2(level), Var_c the mean of the two
//      pilots' own unbiased sample variances (2 (pilot_spp - 1) degrees of freedom per channel,
//      per pixel, not pooled over neighbours) and level the pilots' mean over R, G, B;
//   2. the adaptive frame A (settings as given) took n_i samples (its spp layer), so its pixel
//      error is e_A,i^2 = s2_i / n_i, and a fixed count N gives s2_i / N: the fixed count with
//      A's q-quantile error is N = Q_q(s2) / Q_q(s2 / n). That frame F is rendered and timed.
// The model s2 / n is the error of n independent samples, the estimate the adaptive sampler
// stops on; mien's Owen-scrambled Sobol samples do better (two 32-spp frames differ by 0.56 of
// it, Adaptive.VarianceLayerPredictsTheSpreadBetweenSeeds), for both frames alike. The dome's
// pixels have no variance, so the quantile over all pixels is a higher one over the rest.
// A mean error over the pixels cannot show what a per-pixel target buys: sampling every pixel to
// the same error costs sum_i s2_i / T^2, exactly what a fixed count with the same mean error
// costs (N s2-mean = P mean(s2) / T^2), so adaptive sampling cannot beat fixed spp by that measure
// except where per-sample costs differ. The mean squared error in that measure, mean_c (x_c -
// mu_c)^2 / error_norm2(level), is still measured (from (A - P1)(A - P2), whose expectation is A's variance term, and the
// same for F) and printed beside the model's prediction mean(s2 / n) as a check of the model,
// with the fixed count that matches it (N = pilot_spp * relMSE(P) / relMSE(A)) and that count's
// time scaled from F's (a fixed frame's time is its build plus a per-sample cost).
// Times are the renderer's wall seconds (scene build + sampling) of A and of F, and the CPU
// seconds of their sampling over all threads (steadier when other jobs share the machine).
struct FinalBench {
  double quantile = 0.99;
  double adaptive_seconds = 0, fixed_seconds = 0, ratio = 0;
  double adaptive_cpu_seconds = 0, fixed_cpu_seconds = 0, cpu_ratio = 0;  // sampling, all threads
  double adaptive_mean_spp = 0;
  int fixed_spp = 0;                           // equal q-quantile pixel error
  double q_error_adaptive = 0, q_error_fixed = 0;  // that quantile's pixel error
  struct Quantile { double q, error_adaptive; int fixed_spp; };
  std::vector<Quantile> other_quantiles;       // 0.9 and 0.999, for context (not rendered)
  // The same quantile over the subject's pixels only (alpha > 0 in both pilots), for context:
  // over all pixels, the background (most of a default frame, converged at min_spp) makes the
  // q-quantile a higher one of the subject's errors than q, so the figure above depends on the
  // framing (in a close-up filling the frame the two agree). Not rendered; its time is scaled from
  // the fixed frame's. subject_fraction: the share of the frame's pixels they are.
  Quantile subject{};
  double subject_fraction = 0;
  double rel_mse_pilot = 0, rel_mse_adaptive = 0, rel_mse_fixed = 0;  // measured
  double rel_mse_adaptive_model = 0;           // mean(s2 / n), the model's prediction
  double rel_mse_pilot_model = 0;              // mean(s2) / pilot_spp, the same for a pilot
  // Where the adaptive frame's quantile error comes from, over the subject's pixels: their errors
  // s2_i / n_i over T (median and 0.95 quantile), and the ratio of that error to the adaptive
  // frame's own estimate when the pixel stopped (its variance layer: sqrt(e_A^2 / e_est^2), median
  // and 0.95 quantile). A pixel stops once its estimate is below T, so the spread of that ratio
  // (the estimate's own noise from n samples) sets how far above T the quantile pixels sit.
  double subject_error_over_t_median = 0, subject_error_over_t_q95 = 0;
  double stop_estimate_ratio_median = 0, stop_estimate_ratio_q95 = 0;
  int fixed_spp_mean = 0;                      // equal mean squared error
  double fixed_seconds_mean = 0, ratio_mean = 0;  // its time scaled from F's, and the ratio
  // Context for the ratio: the mean count an oracle would need for every pixel to reach the
  // fixed frame's q-quantile error (s2_i / e^2, within min_spp .. spp), and the fraction of pixels
  // whose adaptive error s2_i / n_i is above that error by more than 2x, with how many of them
  // stopped below the cap (stopped early on their own variance estimate).
  double oracle_mean_spp = 0;
  double frac_over2 = 0, frac_over2_uncapped = 0;
  double fixed_build_seconds = 0;
  double pilot_seconds = 0, pilot_build_seconds = 0, pilot_cpu_seconds = 0;  // the faster pilot
  // A fixed frame's cost is its scene build plus a constant cost per sample, so the fixed count's
  // time also follows from the pilots' (they are fixed frames): build + sampling * N / pilot_spp,
  // in wall and CPU seconds. Printed beside the rendered fixed frame's as a check; with
  // `render_fixed` false (a 1080p frame at several hundred spp takes hours on two cores) it is
  // the fixed side's figure, and the fixed frame F is not rendered (rel_mse_fixed stays 0).
  bool fixed_rendered = true;
  double fixed_seconds_from_pilots = 0, fixed_cpu_seconds_from_pilots = 0;
  // A fixed count's wall time, scaled from the fixed frame's (build + per-sample cost).
  double fixed_seconds_at(int spp) const {
    return fixed_build_seconds + (fixed_seconds - fixed_build_seconds) * spp / fixed_spp;
  }
};
// `adaptive.noise_threshold` must be > 0. `log` (may be empty) hears one line per step; `keep`
// (may be empty) is handed each frame as it is rendered: "pilot1", "pilot2" (with variance
// layers), "adaptive" (with its variance layer: its own estimate where each pixel stopped) and,
// when rendered, "fixed".
using FrameSink = std::function<void(const std::string& name, const Image& frame)>;
FinalBench bench_final(const Scene& scene, const RenderSettings& adaptive, int pilot_spp,
                       const std::function<void(const std::string&)>& log = {}, bool render_fixed = true,
                       const FrameSink& keep = {});

// Peak resident set size of this process so far, bytes.
size_t peak_rss_bytes();

}  // namespace mien::render
