#include "render/bench.h"

#include <sys/resource.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <vector>

#include <glm/geometric.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "render/bsdf.h"
#include "render/embree_scene.h"
#include "render/film.h"
#include "render/renderer.h"
#include "render/sampler.h"

namespace mien::render {

size_t peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<size_t>(u.ru_maxrss) * 1024u;  // Linux reports KiB
}

RenderBench bench_render(const Scene& scene, const RenderSettings& settings) {
  RenderBench b;
  RenderStats stats;
  render_frame(scene, settings, {}, &stats);
  b.renderer_rays = stats.rays;
  b.render_seconds = stats.render_seconds;
  b.build_seconds = stats.build_seconds;
  b.renderer_rays_per_s = stats.render_seconds > 0 ? static_cast<double>(stats.rays) / stats.render_seconds : 0;

  const int threads = settings.threads > 0 ? settings.threads : tbb::this_task_arena::max_concurrency();
  tbb::task_arena arena(threads);
  std::unique_ptr<EmbreeScene> accel;
  arena.execute([&] { accel = std::make_unique<EmbreeScene>(scene, settings.final_quality); });
  b.triangles = accel->triangle_count();
  const glm::vec3 lo = accel->bounds_min(), hi = accel->bounds_max();
  // As many raw rays as the renderer traced (at least 1M), in blocks.
  const std::uint64_t n = std::max<std::uint64_t>(1u << 20, b.renderer_rays);
  const std::uint64_t block = 4096;
  std::atomic<std::uint64_t> hits{0};
  const auto t0 = std::chrono::steady_clock::now();
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::uint64_t>(0, (n + block - 1) / block, 1),
                      [&](const tbb::blocked_range<std::uint64_t>& r) {
      _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
      _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
      RTCIntersectContext ctx;
      std::uint64_t local = 0;
      for (std::uint64_t blk = r.begin(); blk != r.end(); ++blk) {
        Rng rng(hash_words(0xbe4c, blk));
        for (std::uint64_t i = 0; i < block && blk * block + i < n; ++i) {
          const glm::vec3 o = lo + (hi - lo) * glm::vec3(rng.next_float(), rng.next_float(), rng.next_float());
          const glm::vec3 d = sample_uniform_sphere({rng.next_float(), rng.next_float()});
          RTCRayHit rh{};
          rh.ray.org_x = o.x; rh.ray.org_y = o.y; rh.ray.org_z = o.z;
          rh.ray.dir_x = d.x; rh.ray.dir_y = d.y; rh.ray.dir_z = d.z;
          rh.ray.tnear = 0.f;
          rh.ray.tfar = 1e30f;
          rh.ray.mask = 0xffffffffu;
          rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
          rtcInitIntersectContext(&ctx);
          ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
          rtcIntersect1(accel->handle(), &ctx, &rh);
          local += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
        }
      }
      hits += local;
    });
  });
  const auto t1 = std::chrono::steady_clock::now();
  b.raw_rays = n;
  b.raw_seconds = std::chrono::duration<double>(t1 - t0).count();
  b.embree_raw_rays_per_s = b.raw_seconds > 0 ? static_cast<double>(n) / b.raw_seconds : 0;
  b.ratio = b.embree_raw_rays_per_s > 0 ? b.renderer_rays_per_s / b.embree_raw_rays_per_s : 0;
  b.peak_rss_bytes = peak_rss_bytes();
  return b;
}

namespace {

// Sum over pixels of mean_c (x - y)(x - z) / error_norm2(level) (the target's own measure,
// render/renderer.h: the mean over R, G, B, as per_sample_error_var's s2), the level the pilots'
// mean over channels. For x independent of y and z, and y, z unbiased, its expectation is x's
// variance term; with y = z = the other pilot it is twice the pilot's.
double error_sum(const Image& x, const Image& y, const Image& z, const Image& p1, const Image& p2) {
  const auto& px = x.find("beauty")->pixels;
  const auto& py = y.find("beauty")->pixels;
  const auto& pz = z.find("beauty")->pixels;
  const auto& pa = p1.find("beauty")->pixels;
  const auto& pb = p2.find("beauty")->pixels;
  double sum = 0;
  for (size_t i = 0; i < px.size() / 4; ++i) {
    double level = 0, d2 = 0;
    for (size_t c = 0; c < 3; ++c) {
      const size_t k = i * 4 + c;
      level += 0.5 * (static_cast<double>(pa[k]) + pb[k]) / 3.0;
      d2 += (static_cast<double>(px[k]) - py[k]) * (static_cast<double>(px[k]) - pz[k]);
    }
    sum += d2 / 3.0 / error_norm2(level);
  }
  return sum;
}

// Per pixel, the variance of one sample in the target's measure: mean_c Var(x_c) /
// error_norm2(level) (render/renderer.h), with Var the mean of the two pilots' own unbiased
// sample variances (their "variance" layers: 2 (pilot_spp - 1) degrees of freedom per channel)
// and the level their mean over R, G, B. Not pooled over neighbours: pooling carried the face's variance onto
// the dome pixels beside the silhouette, whose few samples then counted as large errors.
std::vector<double> per_sample_error_var(const Image& p1, const Image& p2) {
  const auto& pa = p1.find("beauty")->pixels;
  const auto& pb = p2.find("beauty")->pixels;
  const auto& va = p1.find("variance")->pixels;
  const auto& vb = p2.find("variance")->pixels;
  std::vector<double> r(static_cast<size_t>(p1.width) * p1.height);
  for (size_t i = 0; i < r.size(); ++i) {
    double level = 0, var = 0;
    for (size_t c = 0; c < 3; ++c) {
      level += 0.5 * (static_cast<double>(pa[i * 4 + c]) + pb[i * 4 + c]) / 3.0;
      var += 0.5 * (static_cast<double>(va[i * 3 + c]) + vb[i * 3 + c]) / 3.0;
    }
    r[i] = var / error_norm2(level);
  }
  return r;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// The adaptive frame's q-quantile pixel error (per pixel s2_i / n_i, `e2a`) and the fixed count N
// whose q-quantile pixel error (s2_i / N) is no larger: N = Q_q(s2) / Q_q(s2 / n), rounded up.
FinalBench::Quantile equal_error(const std::vector<double>& s2, const std::vector<double>& e2a, double q) {
  const double ea = quantile(e2a, q);
  return {q, std::sqrt(ea), std::clamp(static_cast<int>(std::ceil(quantile(s2, q) / std::max(ea, 1e-30))), 1, 1 << 20)};
}

}  // namespace

FinalBench bench_final(const Scene& scene, const RenderSettings& adaptive, int pilot_spp,
                       const std::function<void(const std::string&)>& log, bool render_fixed,
                       const FrameSink& keep) {
  FinalBench b;
  const double npix = static_cast<double>(adaptive.width) * adaptive.height;
  auto say = [&](const std::string& s) { if (log) log(s); };
  auto render = [&](RenderSettings rs, RenderStats* st) { return render_frame(scene, rs, {}, st); };
  RenderSettings fixed = adaptive;
  fixed.noise_threshold = 0.f;
  fixed.spp = pilot_spp;
  fixed.seed = adaptive.seed + 101;
  fixed.variance_layer = true;
  RenderStats s1, s2st;
  const Image p1 = render(fixed, &s1);
  fixed.seed = adaptive.seed + 202;
  const Image p2 = render(fixed, &s2st);
  if (keep) keep("pilot1", p1), keep("pilot2", p2);
  {
    const bool first = s1.build_seconds + s1.render_seconds <= s2st.build_seconds + s2st.render_seconds;
    const RenderStats& st = first ? s1 : s2st;
    b.pilot_seconds = st.build_seconds + st.render_seconds;
    b.pilot_build_seconds = st.build_seconds;
    b.pilot_cpu_seconds = std::stod((first ? p1 : p2).metadata.at(meta::kRenderCpuSeconds));
  }
  // E (P1 - P2)^2 = 2 Var_P.
  const double var_p = 0.5 * error_sum(p1, p2, p2, p1, p2);
  b.rel_mse_pilot = var_p / npix;
  say("pilot frames: 2 x " + std::to_string(pilot_spp) + " spp, " + std::to_string(b.pilot_seconds) + " s each");

  RenderStats sa;
  RenderSettings with_variance = adaptive;  // the same samples; the layer keeps each pixel's estimate at its stop
  with_variance.variance_layer = true;
  const Image a = render(with_variance, &sa);
  if (keep) keep("adaptive", a);
  b.adaptive_seconds = sa.build_seconds + sa.render_seconds;
  b.adaptive_mean_spp = std::stod(a.metadata.at(meta::kMeanSamples));
  b.adaptive_cpu_seconds = std::stod(a.metadata.at(meta::kRenderCpuSeconds));
  b.rel_mse_adaptive = std::max(1e-12, error_sum(a, p1, p2, p1, p2)) / npix;
  say("adaptive frame: " + std::to_string(b.adaptive_seconds) + " s");

  // Per-pixel squared error (the target's measure): s2_i / n_i for the adaptive frame (n_i its spp layer),
  // s2_i / N for a fixed count N, so the fixed count whose q-quantile pixel error equals the
  // adaptive frame's is N = Q_q(s2) / Q_q(s2 / n).
  const std::vector<double> s2 = per_sample_error_var(p1, p2);
  const auto& spp = a.find("spp")->pixels;
  std::vector<double> e2a(s2.size());
  double predicted = 0;
  for (size_t i = 0; i < s2.size(); ++i) {
    e2a[i] = s2[i] / std::max(1.f, spp[i]);
    predicted += e2a[i];
  }
  b.rel_mse_adaptive_model = predicted / npix;
  {
    double sum = 0;
    for (double v : s2) sum += v;
    b.rel_mse_pilot_model = sum / npix / pilot_spp;
  }

  const FinalBench::Quantile at_q = equal_error(s2, e2a, b.quantile);
  b.q_error_adaptive = at_q.error_adaptive;
  b.fixed_spp = at_q.fixed_spp;
  b.q_error_fixed = std::sqrt(quantile(s2, b.quantile) / b.fixed_spp);
  {
    const double e2 = b.q_error_fixed * b.q_error_fixed;
    double sum = 0;
    size_t over = 0, over_uncapped = 0;
    for (size_t i = 0; i < s2.size(); ++i) {
      sum += std::clamp(s2[i] / e2, static_cast<double>(adaptive.min_spp), static_cast<double>(adaptive.spp));
      if (e2a[i] > 4.0 * e2) {
        ++over;
        if (spp[i] < static_cast<float>(adaptive.spp)) ++over_uncapped;
      }
    }
    b.oracle_mean_spp = sum / npix;
    b.frac_over2 = static_cast<double>(over) / npix;
    b.frac_over2_uncapped = static_cast<double>(over_uncapped) / npix;
  }
  {
    const auto& aa = p1.find("beauty")->pixels;
    const auto& ab = p2.find("beauty")->pixels;
    const auto& ap = a.find("beauty")->pixels;
    const auto& av = a.find("variance")->pixels;
    const double t2 = static_cast<double>(adaptive.noise_threshold) * adaptive.noise_threshold;
    std::vector<double> e2s, s2s, over_t, vs_estimate;
    for (size_t i = 0; i < s2.size(); ++i)
      if (aa[i * 4 + 3] > 0.f && ab[i * 4 + 3] > 0.f) {
        e2s.push_back(e2a[i]);
        s2s.push_back(s2[i]);
        over_t.push_back(std::sqrt(e2a[i] / t2));
        // The adaptive frame's own estimate at its stop, as render/renderer.cpp's pixel_error2.
        double level = 0, var = 0;
        for (size_t c = 0; c < 3; ++c) level += ap[i * 4 + c] / 3.0, var += av[i * 3 + c] / 3.0;
        const double est2 = var / std::max(1.f, spp[i]) / error_norm2(level);
        if (est2 > 0) vs_estimate.push_back(std::sqrt(e2a[i] / est2));
      }
    b.subject_fraction = static_cast<double>(e2s.size()) / npix;
    if (!e2s.empty()) b.subject = equal_error(s2s, e2s, b.quantile);
    b.subject_error_over_t_median = quantile(over_t, 0.5);
    b.subject_error_over_t_q95 = quantile(over_t, 0.95);
    b.stop_estimate_ratio_median = quantile(vs_estimate, 0.5);
    b.stop_estimate_ratio_q95 = quantile(vs_estimate, 0.95);
  }
  for (double q : {0.9, 0.999}) b.other_quantiles.push_back(equal_error(s2, e2a, q));
  // The fixed count with the adaptive frame's mean squared error (variance ~ 1/spp).
  b.fixed_spp_mean = std::max(1, static_cast<int>(std::lround(pilot_spp * b.rel_mse_pilot / b.rel_mse_adaptive)));
  const double scale = static_cast<double>(b.fixed_spp) / pilot_spp;
  b.fixed_seconds_from_pilots = b.pilot_build_seconds + (b.pilot_seconds - b.pilot_build_seconds) * scale;
  b.fixed_cpu_seconds_from_pilots = b.pilot_cpu_seconds * scale;
  b.fixed_rendered = render_fixed;
  if (render_fixed) {
    fixed.seed = adaptive.seed + 303;
    fixed.spp = b.fixed_spp;
    fixed.variance_layer = false;
    RenderStats st;
    const Image f = render_frame(scene, fixed, {}, &st);
    if (keep) keep("fixed", f);
    b.fixed_seconds = st.build_seconds + st.render_seconds;
    b.fixed_build_seconds = st.build_seconds;
    b.rel_mse_fixed = std::max(1e-12, error_sum(f, p1, p2, p1, p2)) / npix;
    b.fixed_cpu_seconds = std::stod(f.metadata.at(meta::kRenderCpuSeconds));
    say("fixed frame: " + std::to_string(fixed.spp) + " spp, " + std::to_string(b.fixed_seconds) + " s");
  } else {
    b.fixed_seconds = b.fixed_seconds_from_pilots;
    b.fixed_build_seconds = b.pilot_build_seconds;
    b.fixed_cpu_seconds = b.fixed_cpu_seconds_from_pilots;
  }
  b.ratio = b.adaptive_seconds > 0 ? b.fixed_seconds / b.adaptive_seconds : 0;
  b.cpu_ratio = b.adaptive_cpu_seconds > 0 ? b.fixed_cpu_seconds / b.adaptive_cpu_seconds : 0;
  // Fixed-spp time is linear in the count (build + per-sample cost): the equal-mean-error count's
  // time from the fixed frame's.
  b.fixed_seconds_mean = b.fixed_seconds_at(b.fixed_spp_mean);
  b.ratio_mean = b.adaptive_seconds > 0 ? b.fixed_seconds_mean / b.adaptive_seconds : 0;
  return b;
}

}  // namespace mien::render
