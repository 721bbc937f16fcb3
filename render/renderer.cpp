#include "render/renderer.h"

#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <mutex>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "core/error.h"
#include "core/files.h"
#include "render/camera.h"
#include "render/embree_scene.h"
#include "render/environment.h"
#include "render/cryptomatte.h"
#include "render/film.h"
#include "render/filter.h"
#include "render/integrator.h"
#include "render/lights.h"
#include "render/materials.h"

namespace mien::render {
namespace {

constexpr int kTile = 16;

double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void check_settings(const RenderSettings& s) {
  if (s.width <= 0 || s.height <= 0 || s.width > 16384 || s.height > 16384)
    throw InputError("render: resolution must be between 1x1 and 16384x16384");
  if (s.spp <= 0 || s.spp > 1 << 20) throw InputError("render: spp must be between 1 and 1048576");
  if (!(s.noise_threshold >= 0.f && s.noise_threshold <= 1.f))
    throw InputError("render: noise_threshold must be in [0, 1] (0 = fixed spp)");
  if (s.min_spp < 1 || s.min_spp > 1 << 20) throw InputError("render: min_spp must be between 1 and 1048576");
  if (s.max_bounces < 0 || s.max_bounces > 1024) throw InputError("render: max_bounces must be 0..1024");
  if (!(s.camera_reflection_min >= 0.f && s.camera_reflection_min < 1.f))
    throw InputError("render: camera_reflection_min must be in [0, 1)");
  if (s.sss_walks < 1 || s.sss_walks > 64) throw InputError("render: sss_walks must be 1..64");
  if (s.sss_max_steps <= 0 || s.sss_max_steps > 1 << 20) throw InputError("render: sss_max_steps must be positive");
  if (s.threads < 0) throw InputError("render: threads must be >= 0");
  if (!(s.filter_width_px > 0.f && s.filter_width_px <= 16.f)) throw InputError("render: filter width must be in (0, 16]");
}

struct Layers {
  ImageLayer *beauty, *albedo, *normal, *depth, *diffuse, *specular, *sss, *wrinkle, *spp, *crypto[2];
  ImageLayer* variance;  // only with RenderSettings::variance_layer
};

// The frame's image with every layer (renderer.h lists them), and pointers to the layers.
Image make_image(const RenderSettings& settings, Layers* L) {
  Image image;
  image.width = settings.width;
  image.height = settings.height;
  image.add_layer("beauty", {"R", "G", "B", "A"}, PixelType::Half);
  image.add_layer("albedo", {"albedo.R", "albedo.G", "albedo.B"}, PixelType::Half);
  image.add_layer("N", {"N.X", "N.Y", "N.Z"}, PixelType::Float);
  image.add_layer("Z", {"Z"}, PixelType::Float);
  image.add_layer("diffuse", {"diffuse.R", "diffuse.G", "diffuse.B"}, PixelType::Half);
  image.add_layer("specular", {"specular.R", "specular.G", "specular.B"}, PixelType::Half);
  image.add_layer("sss", {"sss.R", "sss.G", "sss.B"}, PixelType::Half);
  image.add_layer("wrinkle", {"wrinkle.depth", "wrinkle.fine", "wrinkle.crease"}, PixelType::Float);
  image.add_layer("spp", {"spp"}, PixelType::Float);
  for (int k = 0; k < kCryptoRanks / 2; ++k) {
    const std::string name = std::string(kCryptoType) + (k < 10 ? "0" : "") + std::to_string(k);
    image.add_layer(name, {name + ".R", name + ".G", name + ".B", name + ".A"}, PixelType::Float);
  }
  if (settings.variance_layer) image.add_layer("variance", {"variance.R", "variance.G", "variance.B"}, PixelType::Float);
  // add_layer may reallocate the vector: take the pointers once all layers exist.
  *L = {image.find("beauty"), image.find("albedo"), image.find("N"), image.find("Z"),
        image.find("diffuse"), image.find("specular"), image.find("sss"), image.find("wrinkle"),
        image.find("spp"), {image.find(std::string(kCryptoType) + "00"), image.find(std::string(kCryptoType) + "01")},
        image.find("variance")};
  return image;
}

// One pixel's running sums, with the beauty's squares (in double) for its sample variance.
struct PixelAccum {
  PathSample sum;
  glm::dvec3 sum_sq{0.0};
  int n = 0;
  int target = 0;  // the count the next round takes it to
  bool active = true;
  std::array<std::uint32_t, kCryptoEntries + 1> hits{};  // camera samples per first-hit entry
};

// The unbiased sample variance of the pixel's beauty samples, per channel (0 below two samples).
glm::dvec3 sample_variance(const PixelAccum& a) {
  if (a.n < 2) return glm::dvec3(0.0);
  const double n = a.n;
  const glm::dvec3 mean = glm::dvec3(a.sum.beauty) / n;
  return glm::max((a.sum_sq - n * mean * mean) / (n - 1.0), glm::dvec3(0.0));
}

// Adaptive sampling's squared error estimate (see renderer.h): mean_c s_c^2 / n / error_norm2(level),
// with s_c^2 the unbiased sample variance of the pixel's n samples in channel c.
float pixel_error2(const PixelAccum& a) {
  const double n = a.n;
  const glm::dvec3 mean = glm::dvec3(a.sum.beauty) / n;
  const glm::dvec3 var = sample_variance(a);
  return static_cast<float>((var.x + var.y + var.z) / 3.0 / n / error_norm2((mean.x + mean.y + mean.z) / 3.0));
}

// A tile's pixel rectangle [x0, x1) x [y0, y1).
struct Tile {
  int x0, y0, x1, y1;
  int w() const { return x1 - x0; }
  int h() const { return y1 - y0; }
};

// Samples tiles: the fixed count, or adaptively to the noise target; the read-only frame state
// every tile shares.
class TileSampler {
 public:
  TileSampler(const Scene& scene, const RenderSettings& settings, const CameraModel& camera,
              const BlackmanHarrisFilter& filter, const Integrator& integrator, int min_spp)
      : scene_(scene), settings_(settings), camera_(camera), filter_(filter), integrator_(integrator),
        min_spp_(min_spp) {}

  // Fills `acc` (tile pixels in row order) with the tile's samples; returns the rays traced.
  std::uint64_t sample(const Tile& t, std::vector<PixelAccum>& acc, std::vector<float>& err) const {
    acc.assign(static_cast<size_t>(t.w() * t.h()), PixelAccum{});
    std::uint64_t rays = 0;
    if (settings_.noise_threshold > 0.f) {
      sample_adaptive(t, acc, err, rays);
    } else {
      for (PixelAccum& a : acc) a.target = settings_.spp;
      take_all(t, acc, rays);
    }
    return rays;
  }

 private:
  // Samples [a.n, to) of pixel (x, y), in index order.
  void take(PixelAccum& a, int x, int y, int to, std::uint64_t& rays) const {
    const PixelSampler sampler{settings_.seed, settings_.frame, x, y};
    for (int s = a.n; s < to; ++s) {
      const auto index = static_cast<std::uint32_t>(s);
      const glm::vec2 offset = filter_.sample(sampler.get2d(index, 0));
      const glm::vec2 film(static_cast<float>(x) + 0.5f + offset.x, static_cast<float>(y) + 0.5f + offset.y);
      const Ray ray = camera_.generate(film, sampler.get2d(index, 2));
      const PathSample p = integrator_.trace(ray, sampler, index);
      PathSample& sum = a.sum;
      sum.beauty += p.beauty;
      sum.diffuse += p.diffuse;
      sum.specular += p.specular;
      sum.sss += p.sss;
      sum.albedo += p.albedo;
      sum.normal += p.normal;
      sum.distance += p.distance;
      sum.alpha += p.alpha;
      sum.wrinkle += p.wrinkle;
      sum.wrinkle_fine += p.wrinkle_fine;
      sum.wrinkle_crease += p.wrinkle_crease;
      a.sum_sq += glm::dvec3(p.beauty) * glm::dvec3(p.beauty);
      ++a.hits[p.alpha > 0.f ? static_cast<size_t>(crypto_entry(p.part, p.hair, scene_.brows_as_curves)) : 0u];
      rays += p.rays;
    }
    a.n = to;
  }

  // Every active pixel of the tile up to its target count.
  void take_all(const Tile& t, std::vector<PixelAccum>& acc, std::uint64_t& rays) const {
    for (int y = t.y0; y < t.y1; ++y)
      for (int x = t.x0; x < t.x1; ++x) {
        PixelAccum& a = acc[static_cast<size_t>((y - t.y0) * t.w() + x - t.x0)];
        if (a.active) take(a, x, y, a.target, rays);
      }
  }

  // Rounds (renderer.h): every pixel takes min_spp samples; then each pixel still active is
  // tested on its own error estimate and its 3x3 neighbourhood's within the tile, and one not yet
  // below the target is given the count its estimate asks for (between an eighth more and twice
  // as many). Only this tile's own samples decide, so the result does not depend on the thread
  // count or tile order.
  void sample_adaptive(const Tile& t, std::vector<PixelAccum>& acc, std::vector<float>& err,
                       std::uint64_t& rays) const {
    const int tw = t.w(), th = t.h();
    const double t2 = static_cast<double>(settings_.noise_threshold) * settings_.noise_threshold;
    err.assign(acc.size(), 0.f);
    for (PixelAccum& a : acc) a.target = min_spp_;
    take_all(t, acc, rays);
    for (;;) {
      for (size_t i = 0; i < acc.size(); ++i)
        if (acc[i].active) err[i] = pixel_error2(acc[i]);
      bool any = false;
      for (int ty = 0; ty < th; ++ty)
        for (int tx = 0; tx < tw; ++tx) {
          PixelAccum& a = acc[static_cast<size_t>(ty * tw + tx)];
          if (!a.active) continue;
          // The larger of the pixel's own squared error and the mean over its 3x3 window (each
          // pixel by its own level): the window steadies the estimate of a
          // pixel whose few samples happen to agree, its own keeps a noisy pixel among quiet ones
          // (the skin's edge against the dome) from stopping on its neighbours' account.
          double mean = 0.0;
          int cells = 0;
          for (int wy = std::max(0, ty - 1); wy <= std::min(th - 1, ty + 1); ++wy)
            for (int wx = std::max(0, tx - 1); wx <= std::min(tw - 1, tx + 1); ++wx, ++cells)
              mean += err[static_cast<size_t>(wy * tw + wx)];
          const double e2 = std::max(static_cast<double>(err[static_cast<size_t>(ty * tw + tx)]), mean / cells);
          if (e2 < t2 || a.n >= settings_.spp) {
            a.active = false;
            continue;
          }
          // The error falls as 1/sqrt(n): n e2 / T^2 samples reach the target. Growing by at
          // least an eighth (4 samples) and at most doubling bounds both the number of rounds
          // and what a wrong estimate can cost; counts stay even.
          const double least = a.n + std::max(4, a.n / 8), most = std::max(2.0 * a.n, least);
          const int to = static_cast<int>(std::clamp(std::ceil(a.n * e2 / t2), least, most));
          a.target = std::min(settings_.spp, (to + 1) & ~1);
          any = true;
        }
      if (!any) break;
      take_all(t, acc, rays);
    }
  }

  const Scene& scene_;
  const RenderSettings& settings_;
  const CameraModel& camera_;
  const BlackmanHarrisFilter& filter_;
  const Integrator& integrator_;
  const int min_spp_;
};

// The tile's pixel means into the image's layers, and its Cryptomatte ranks.
void write_tile(const Tile& t, const std::vector<PixelAccum>& acc, const Layers& L, int width,
                const float* crypto_ids) {
  for (int y = t.y0; y < t.y1; ++y)
    for (int x = t.x0; x < t.x1; ++x) {
      const PixelAccum& a = acc[static_cast<size_t>((y - t.y0) * t.w() + x - t.x0)];
      const PathSample& sum = a.sum;
      const float inv_n = 1.f / static_cast<float>(a.n);
      const size_t i = static_cast<size_t>(y) * width + x;
      auto put3 = [&](ImageLayer* l, glm::vec3 v) {
        for (int c = 0; c < 3; ++c) l->pixels[i * 3 + static_cast<size_t>(c)] = v[c];
      };
      for (int c = 0; c < 3; ++c) L.beauty->pixels[i * 4 + static_cast<size_t>(c)] = sum.beauty[c] * inv_n;
      L.beauty->pixels[i * 4 + 3] = sum.alpha * inv_n;
      put3(L.albedo, sum.albedo * inv_n);
      const float nl = glm::length(sum.normal);
      put3(L.normal, nl > 0.f ? sum.normal / nl : glm::vec3(0.f));
      // Mean distance over the samples that hit (0 where none did).
      L.depth->pixels[i] = sum.alpha > 0.f ? sum.distance / sum.alpha : 0.f;
      put3(L.diffuse, sum.diffuse * inv_n);
      put3(L.specular, sum.specular * inv_n);
      put3(L.sss, sum.sss * inv_n);
      L.wrinkle->pixels[i * 3] = sum.wrinkle * inv_n;
      L.wrinkle->pixels[i * 3 + 1] = sum.wrinkle_fine * inv_n;
      L.wrinkle->pixels[i * 3 + 2] = sum.wrinkle_crease * inv_n;
      L.spp->pixels[i] = static_cast<float>(a.n);
      if (L.variance) put3(L.variance, glm::vec3(sample_variance(a)));
      // Cryptomatte ranks: entries by coverage (descending), ties by entry index.
      int order[kCryptoEntries];
      for (int e = 0; e < kCryptoEntries; ++e) order[e] = e + 1;
      std::stable_sort(order, order + kCryptoEntries,
                       [&](int p, int q) { return a.hits[static_cast<size_t>(p)] > a.hits[static_cast<size_t>(q)]; });
      for (int k = 0; k < kCryptoRanks; ++k) {
        const std::uint32_t h = a.hits[static_cast<size_t>(order[k])];
        float* px = &L.crypto[k / 2]->pixels[i * 4 + static_cast<size_t>(2 * (k % 2))];
        px[0] = h > 0 ? crypto_ids[order[k]] : 0.f;
        px[1] = static_cast<float>(h) * inv_n;
      }
    }
}

// What a render's EXR records about it (film.h, meta).
void write_metadata(Image& image, const RenderSettings& settings, int min_spp, std::uint64_t samples,
                    std::uint64_t rays, double render_s, double cpu_s, double frame_cpu_s,
                    const CameraModel& camera) {
  image.metadata[meta::kSeed] = std::to_string(settings.seed);
  image.metadata[meta::kSamples] = std::to_string(settings.spp);
  image.metadata[meta::kMeanSamples] =
      std::to_string(static_cast<double>(samples) / (double(settings.width) * settings.height));
  if (settings.noise_threshold > 0.f) {
    char t[32];
    std::snprintf(t, sizeof t, "%g", static_cast<double>(settings.noise_threshold));
    image.metadata[meta::kNoiseThreshold] = t;
    image.metadata[meta::kMinSamples] = std::to_string(min_spp);
  }
  for (const auto& [key, value] : cryptomatte_metadata()) image.metadata[key] = value;
  image.metadata[meta::kFrame] = std::to_string(settings.frame);
  image.metadata[meta::kMaxBounces] = std::to_string(settings.max_bounces);
  image.metadata[meta::kSssWalks] = std::to_string(settings.sss_walks);
  image.metadata[meta::kWidth] = std::to_string(settings.width);
  image.metadata[meta::kHeight] = std::to_string(settings.height);
  image.metadata[meta::kColourSpace] = meta::kSceneLinear;
  image.metadata[meta::kVersion] = mien::version();
  char seconds[32];  // the tiles' wall time, as RenderStats::render_seconds (for `mien movie --summary`)
  std::snprintf(seconds, sizeof seconds, "%.3f", render_s);
  image.metadata[meta::kRenderSeconds] = seconds;
  // CPU seconds of the tile render over all threads and the rays it traced: a cost measure that
  // does not depend on how busy the machine is (for noise-per-time comparisons).
  image.metadata[meta::kRenderCpuSeconds] = std::to_string(cpu_s);
  // The same with the scene build (BVH, lights, materials): what this frame cost, without the
  // process's other work (animation, subdivision), for comparisons with other renderers.
  image.metadata[meta::kFrameCpuSeconds] = std::to_string(frame_cpu_s);
  image.metadata[meta::kRays] = std::to_string(rays);
  image.matrices["worldToCamera"] = camera.world_to_camera();
  image.matrices["worldToNDC"] = camera.world_to_ndc();
}

}  // namespace

Image render_frame(const Scene& scene, const RenderSettings& settings,
                   const RenderProgress& progress, RenderStats* stats) {
  check_settings(settings);
  for (size_t i = 0; i < scene.meshes.size(); ++i) check_mesh(scene.meshes[i], i);
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = process_cpu_seconds();
  const int threads = settings.threads > 0 ? settings.threads : tbb::this_task_arena::max_concurrency();
  tbb::task_arena arena(threads);

  const CameraModel camera(scene.camera, settings.width, settings.height);
  const LightSet lights(scene.lights);
  const EnvironmentMap env(scene.environment);
  const MaterialContext materials(scene);
  const BlackmanHarrisFilter filter(settings.filter_width_px);
  std::unique_ptr<EmbreeScene> accel;
  arena.execute([&] { accel = std::make_unique<EmbreeScene>(scene, settings.final_quality); });
  const Integrator integrator(*accel, lights, env, materials, settings);
  const auto t1 = std::chrono::steady_clock::now();
  const double cpu1 = process_cpu_seconds();

  Layers L{};
  Image image = make_image(settings, &L);
  float crypto_ids[kCryptoEntries + 1] = {0.f};
  for (int e = 1; e <= kCryptoEntries; ++e) crypto_ids[e] = cryptomatte_id(kCryptoNames[static_cast<size_t>(e - 1)]);

  // A sample variance needs two samples; rounds keep even counts.
  const int min_spp = std::min(settings.spp, std::max(2, settings.min_spp + (settings.min_spp & 1)));
  const TileSampler sampler(scene, settings, camera, filter, integrator, min_spp);
  const int tiles_x = (settings.width + kTile - 1) / kTile;
  const int tiles_y = (settings.height + kTile - 1) / kTile;
  const int total_tiles = tiles_x * tiles_y;
  std::atomic<std::uint64_t> total_rays{0}, total_samples{0};
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, total_tiles, 1), [&](const tbb::blocked_range<int>& r) {
      _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
      _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
      std::vector<PixelAccum> acc;
      std::vector<float> err;
      for (int tile = r.begin(); tile != r.end(); ++tile) {
        const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
        const Tile t{x0, y0, std::min(x0 + kTile, settings.width), std::min(y0 + kTile, settings.height)};
        total_rays += sampler.sample(t, acc, err);
        std::uint64_t samples = 0;
        for (const PixelAccum& a : acc) samples += static_cast<std::uint64_t>(a.n);
        total_samples += samples;
        write_tile(t, acc, L, settings.width, crypto_ids);
        const int d = ++done;
        if (progress) {
          std::lock_guard<std::mutex> lock(progress_mutex);
          progress(d, total_tiles, static_cast<double>(total_rays.load()));
        }
      }
    });
  });
  const auto t2 = std::chrono::steady_clock::now();
  const double cpu2 = process_cpu_seconds();
  const double cpu_s = cpu2 - cpu1;
  const double render_s = std::chrono::duration<double>(t2 - t1).count();
  write_metadata(image, settings, min_spp, total_samples.load(), total_rays.load(), render_s, cpu_s, cpu2 - cpu0, camera);
  if (stats) {
    stats->build_seconds = std::chrono::duration<double>(t1 - t0).count();
    stats->render_seconds = render_s;
    stats->rays = total_rays.load();
  }
  return image;
}

}  // namespace mien::render
