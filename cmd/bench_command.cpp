// mien bench anim|render: speed figures, measured in one run (never compared against numbers in
// a file: these machines are shared and noisy).
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <thread>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "cmd/commands.h"
#include "cmd/job.h"
#include "cmd/shot.h"
#include "core/files.h"
#include "render/bench.h"
#include "render/film.h"

namespace mien::cmd {

namespace {

const CommandSpec kSpec{
    "bench",
    "mien bench anim|render [SCENE|UTTERANCE] [options]",
    "anim:   the animation core for the default head — rules, muscles + springs, wrinkles,\n"
    "        subdivision (level 3) — per stage and in total in ms/frame: the serial baseline and the\n"
    "        fast core on one core (CPU time), the fast core on all cores (--threads N; wall time),\n"
    "        the speed-ups, and whether all three give bit-identical frames (exit 1 if not).\n"
    "render: the renderer's rays per second on the default head beside Embree's raw incoherent\n"
    "        rtcIntersect1 throughput on the same geometry, their ratio, and the peak memory\n"
    "        (default 1920x1080, 1 spp, subdivision level 3, frame 20).\n"
    "render --final: adaptive sampling to the default final noise target (or --noise-threshold)\n"
    "        against fixed spp at the same error (each pixel's error in the target's measure, at the\n"
    "        0.99 quantile over the pixels), at 1920x1080 on the default scene: both times and\n"
    "        their ratio (the error is estimated from independent pilot frames, see\n"
    "        render/bench.h), the same over the subject's pixels alone (alpha > 0), and at\n"
    "        equal mean error.",
    with_render_options({{"--frame", "N", "which frame to measure (render; default 20)"},
                         {"--final", "", "render: adaptive vs fixed sampling at equal error"},
                         {"--pilot-spp", "N", "render --final: samples of the two pilot frames (default 128)"},
                         {"--fixed-from-pilots", "", "render --final: time the fixed count from the pilots' per-sample cost instead of rendering it"},
                         {"--keep", "DIR", "render --final: also write the frames it renders to DIR/{pilot1,pilot2,adaptive,fixed}.exr"}}),
    2};

// 64-bit digest of a frame's skin cage and refined meshes (positions, normals, wrinkle depth),
// to show that the baseline, one-core and multi-core runs produce the same bits.
struct Digest {
  std::uint64_t h = 0x9e3779b97f4a7c15ull;
  template <class T>
  void add(const std::vector<T>& v) {
    const auto* p = reinterpret_cast<const unsigned char*>(v.data());
    const size_t n = v.size() * sizeof(T);
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
      std::uint64_t w;
      std::memcpy(&w, p + i, 8);
      h = (h ^ w) * 0x100000001b3ull;
      h ^= h >> 29;
    }
    for (; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ull;
    h ^= n;
  }
};

struct AnimRun {
  double rig = 0, wrinkle = 0, subdiv = 0;  // ms per frame
  double displace = 0;                      // ms per frame, the fine lines (render-time, after the core)
  double iterations = 0;                    // the spring relaxation's, per frame
  double wall_total = 0, cpu_total = 0;     // ms per frame (rig + wrinkles + subdivision)
  std::uint64_t digest = 0;
};

// All frames of the shot from rest; one-core runs report CPU time (robust on a shared, loaded
// machine), multi-core runs wall time.
AnimRun run_anim(Shot& shot, bool reference, int threads, int frames) {
  AnimRun r;
  Digest d;
  shot.set_reference(reference);
  shot.restart();
  tbb::task_arena arena(threads);
  arena.execute([&] {
    for (int f = 1; f <= frames; ++f) {
      const ShotFrame& fr = shot.advance_to(f);
      const ShotTimings& t = shot.timings();
      const bool cpu = threads == 1;
      r.rig += cpu ? t.rig_cpu_ms : t.rig_ms;
      r.wrinkle += cpu ? t.wrinkle_cpu_ms : t.wrinkle_ms;
      r.subdiv += cpu ? t.subdivision_cpu_ms : t.subdivision_ms;
      r.displace += cpu ? t.displacement_cpu_ms : t.displacement.milliseconds;
      r.iterations += t.relax_iterations;
      r.wall_total += t.rig_ms + t.wrinkle_ms + t.subdivision_ms;
      r.cpu_total += t.rig_cpu_ms + t.wrinkle_cpu_ms + t.subdivision_cpu_ms;
      d.add(fr.face.skin);
      for (const auto& m : fr.meshes) {
        d.add(m.P);
        d.add(m.N);
        d.add(m.wrinkle);
      }
    }
    for (double* v : {&r.rig, &r.wrinkle, &r.subdiv, &r.displace, &r.iterations, &r.wall_total, &r.cpu_total}) *v /= frames;
  });
  r.digest = d.h;
  shot.set_reference(false);
  return r;
}

int bench_anim(const ParsedArgs& args) {
  RenderJob job = make_render_job(args);
  const int many = job.threads > 0 ? job.threads : static_cast<int>(std::thread::hardware_concurrency());
  tbb::global_control allow(tbb::global_control::max_allowed_parallelism, std::max(1, many));
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_ptr<Shot> shot_ptr;
  tbb::task_arena(1).execute([&] { shot_ptr = std::make_unique<Shot>(job.scene, job.shot); });
  Shot& shot = *shot_ptr;
  const double setup_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const int frames = shot.frame_range().last;  // a scene's `frames` line shortens the run (profiling)
  double rules_ms = 0;
  tbb::task_arena(1).execute([&] { rules_ms = anim::bench_rules_ms(shot.animation().utterance, 5) / shot.frame_count(); });
  const double ten_s_ms = anim::bench_rules_ms(anim::load_utterance(data_file("utterances/ten_seconds.utt")), 5);

  const AnimRun base = run_anim(shot, true, 1, frames);
  const AnimRun one = run_anim(shot, false, 1, frames);
  const AnimRun multi = many > 1 ? run_anim(shot, false, many, frames) : one;

  double load = 0;
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load) != 1) load = 0;
    std::fclose(f);
  }
  const auto& head = shot.head();
  std::printf("mien bench anim: %s, %d frames at %g fps; %u hardware threads, load average %.1f\n",
              job.scene.utterance.filename().c_str(), frames, job.scene.fps, std::thread::hardware_concurrency(), load);
  std::printf("  head: %d skin control faces, %zu rigid parts; set-up (head, muscles, stencils) %.0f ms once\n",
              head.skin.face_count(), head.parts.size(), setup_ms);
  std::printf("  skin refined to level %d: %zu triangles\n", job.scene.subdivision,
              shot.advance_to(frames).meshes[0].triangle_count());
  std::printf("  ms per frame        baseline    1 core  %2d cores   (baseline: the serial reference loops on one\n"
              "                                                      core; 1-core columns CPU time, %d cores wall time)\n",
              many, many);
  auto row = [&](const char* name, double b, double o, double m) {
    std::printf("  %-20s %7.3f %9.3f %9.3f\n", name, b, o, m);
  };
  row("rules -> tracks", rules_ms, rules_ms, rules_ms);
  row("muscles + springs", base.rig, one.rig, multi.rig);
  row("wrinkles", base.wrinkle, one.wrinkle, multi.wrinkle);
  row("subdivision", base.subdiv, one.subdiv, multi.subdiv);
  const double tb = rules_ms + base.rig + base.wrinkle + base.subdiv;
  const double t1 = rules_ms + one.rig + one.wrinkle + one.subdiv;
  const double tm = rules_ms + multi.rig + multi.wrinkle + multi.subdiv;
  row("total", tb, t1, tm);
  std::printf("  then, at render time (not in the total):\n");
  row("fine-line displace", base.displace, one.displace, multi.displace);
  std::printf("  speed-up vs baseline          %8.2fx %8.2fx   (%d cores vs 1 core: %.2fx)\n", tb / t1, tb / tm, many,
              t1 / tm);
  std::printf("  wall time of the 1-core runs: baseline %.1f, fast %.1f ms/frame (a loaded machine inflates these)\n",
              rules_ms + base.wall_total, rules_ms + one.wall_total);
  std::printf("  spring relaxation: %.1f iterations per frame (baseline %.1f)\n", one.iterations, base.iterations);
  std::printf("  a 10-second utterance from rules to tracks: %.2f ms in all\n", ten_s_ms);
  const bool same = one.digest == base.digest && multi.digest == base.digest;
  std::printf("  frames bit-identical to the baseline at 1 and %d cores: %s\n", many, same ? "yes" : "NO");
  std::printf("%.1f ms/frame on one core (target 10: %s), %.1f ms/frame on %d cores\n", t1,
              t1 <= 10.0 ? "met" : "NOT met", tm, many);
  return same ? 0 : 1;
}

int bench_render(const ParsedArgs& args) {
  RenderJob job = make_render_job(args);
  if (!args.has("--res")) job.scene.width = 1920, job.scene.height = 1080;
  if (!args.has("--spp")) job.scene.spp = 1;
  const int frame = args.has("--frame") ? to_int("--frame", *args.get("--frame"), 1, 1000000) : 20;
  Shot shot(job.scene, job.shot);
  const int f = std::min(frame, shot.frame_count());
  shot.advance_to(f);
  const render::Scene scene = shot.render_scene();
  if (args.has("--final")) {
    render::RenderSettings rs = job.render_settings(f);
    rs.final_quality = true;
    if (!(rs.noise_threshold > 0.f)) {
      rs.noise_threshold = scenes::kFinalNoiseThreshold;
      rs.spp = job.scene.max_spp;
    }
    const int pilot = args.has("--pilot-spp") ? to_int("--pilot-spp", *args.get("--pilot-spp"), 2, 4096) : 128;
    const int threads = job.threads ? job.threads : tbb::this_task_arena::max_concurrency();
    std::printf("mien bench render --final: frame %d, %dx%d, noise threshold %g (min %d, max %d spp), %d threads\n", f,
                rs.width, rs.height, static_cast<double>(rs.noise_threshold), rs.min_spp, rs.spp, threads);
    std::fflush(stdout);
    const bool render_fixed = !args.has("--fixed-from-pilots");
    render::FrameSink keep;
    if (auto dir = args.get("--keep")) {
      const std::filesystem::path d = *dir;
      std::filesystem::create_directories(d);
      keep = [d](const std::string& name, const render::Image& frame) { render::write_exr(d / (name + ".exr"), frame); };
    }
    const auto b = render::bench_final(
        scene, rs, pilot,
        [](const std::string& line) {
          std::printf("  (%s)\n", line.c_str());
          std::fflush(stdout);
        },
        render_fixed, keep);
    std::printf("  error measure: each pixel's standard error weighted like the display (the target's own measure) at the %g quantile\n"
                "  over the pixels, from two %d-spp pilot frames and the adaptive frame's spp layer (render/bench.h)\n",
                b.quantile, pilot);
    std::printf("  adaptive to the target  %8.2f s, %8.1f CPU s  (%.1f spp per pixel on average; %g-quantile pixel error %.4f)\n",
                b.adaptive_seconds, b.adaptive_cpu_seconds, b.adaptive_mean_spp, b.quantile, b.q_error_adaptive);
    std::printf("  fixed spp, same error   %8.2f s, %8.1f CPU s  (%d spp; %g-quantile pixel error %.4f)%s\n",
                b.fixed_seconds, b.fixed_cpu_seconds, b.fixed_spp, b.quantile, b.q_error_fixed,
                render_fixed ? "" : "\n                          (from the pilots' per-sample cost, not rendered: --fixed-from-pilots)");
    if (render_fixed)
      std::printf("  (the same from the pilots' per-sample cost: %.2f s, %.1f CPU s; a fixed frame's cost is linear in spp)\n",
                  b.fixed_seconds_from_pilots, b.fixed_cpu_seconds_from_pilots);
    std::printf("  ratio fixed/adaptive    %8.2f wall, %.2f CPU  (goal >= 2)\n", b.ratio, b.cpu_ratio);
    std::printf("  (an oracle giving each pixel the samples for the fixed frame's error needs %.1f spp on average;\n"
                "  pixels over twice that error in the adaptive frame: %.2f %%, %.2f %% of them below the cap)\n",
                b.oracle_mean_spp, 100 * b.frac_over2, 100 * b.frac_over2_uncapped);
    const auto times_adaptive = [&](int spp) { return b.fixed_seconds_at(spp) / b.adaptive_seconds; };
    for (const auto& q : b.other_quantiles)
      std::printf("  (at the %g quantile: adaptive pixel error %.4f, fixed needs %d spp, about %.1fx the adaptive time)\n", q.q,
                  q.error_adaptive, q.fixed_spp, times_adaptive(q.fixed_spp));
    std::printf("  (over the subject's pixels only (alpha > 0, %.1f %% of the frame), at their %g quantile, which does not\n"
                "  depend on how much of the frame the subject fills: adaptive pixel error %.4f, fixed needs %d spp, about\n"
                "  %.2fx the adaptive time)\n",
                100 * b.subject_fraction, b.subject.q, b.subject.error_adaptive, b.subject.fixed_spp,
                times_adaptive(b.subject.fixed_spp));
    std::printf("  (the subject's pixel errors over T: median %.2f, 0.95 quantile %.2f; their error over the adaptive frame's\n"
                "  own estimate when they stopped: median %.2f, 0.95 quantile %.2f, the spread of that estimate's noise)\n",
                b.subject_error_over_t_median, b.subject_error_over_t_q95, b.stop_estimate_ratio_median,
                b.stop_estimate_ratio_q95);
    char fixed_rmse[32] = "not rendered";
    if (b.fixed_rendered) std::snprintf(fixed_rmse, sizeof fixed_rmse, "%.4f", std::sqrt(b.rel_mse_fixed));
    std::printf("  mean squared error in that measure (a mean cannot reward a per-pixel target, render/bench.h): adaptive\n"
                "  RMSE %.4f measured, %.4f by the model; fixed %d spp %s; the same mean error takes %d spp fixed,\n"
                "  about %.2f s (%.2fx the adaptive time; pilots %.4f at %d spp, %.4f by the model)\n",
                std::sqrt(b.rel_mse_adaptive), std::sqrt(b.rel_mse_adaptive_model), b.fixed_spp,
                fixed_rmse,
                b.fixed_spp_mean, b.fixed_seconds_mean, b.ratio_mean, std::sqrt(b.rel_mse_pilot), pilot,
                std::sqrt(b.rel_mse_pilot_model));
    return 0;
  }
  render::RenderSettings settings = job.render_settings(f);
  settings.noise_threshold = 0.f;  // the ray-rate benchmark samples a fixed count
  settings.spp = job.scene.spp;
  const auto r = render::bench_render(scene, settings);
  std::printf("mien bench render: frame %d, %dx%d, %d spp, %zu triangles, %d threads\n", f, job.scene.width,
              job.scene.height, job.scene.spp, r.triangles, job.threads ? job.threads : tbb::this_task_arena::max_concurrency());
  const render::DisplacementStats& d = shot.timings().displacement;
  std::printf("  fine-line displacement (age %g): %zu -> %zu skin triangles (+%.1f MiB), %zu vertices moved, %.1f ms\n",
              job.scene.head.age, d.triangles_before, d.triangles_after, d.bytes_added / (1024.0 * 1024.0),
              d.displaced_vertices, d.milliseconds);
  std::printf("  scene build        %8.3f s\n", r.build_seconds);
  std::printf("  renderer           %8.3f Mray/s  (%llu rays in %.2f s)\n", r.renderer_rays_per_s * 1e-6,
              static_cast<unsigned long long>(r.renderer_rays), r.render_seconds);
  std::printf("  embree raw         %8.3f Mray/s  (rtcIntersect1, incoherent, %llu rays in %.2f s)\n",
              r.embree_raw_rays_per_s * 1e-6, static_cast<unsigned long long>(r.raw_rays), r.raw_seconds);
  std::printf("  ratio renderer/raw %8.3f  (target >= 0.5)\n", r.ratio);
  std::printf("  peak memory        %8.1f MiB\n", r.peak_rss_bytes / (1024.0 * 1024.0));
  return 0;
}

}  // namespace

int bench_command(const std::vector<std::string>& argv) {
  if (wants_help(argv)) {
    std::fputs(help_text(kSpec).c_str(), stdout);
    return 0;
  }
  ParsedArgs args = parse(kSpec, argv);
  if (args.positional.empty()) throw UsageError{"mien bench needs what to measure: anim or render"};
  const std::string what = args.positional[0];
  args.positional.erase(args.positional.begin());
  if (what == "anim") return bench_anim(args);
  if (what == "render") return bench_render(args);
  throw UsageError{"mien bench: unknown benchmark '" + what + "' (anim or render)"};
}

}  // namespace mien::cmd
