#include "cmd/job.h"

#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "anim/textgrid.h"
#include "core/error.h"
#include "core/files.h"
#include "render/film.h"

namespace mien::cmd {

namespace fs = std::filesystem;

std::vector<OptionSpec> rule_options() {
  return {
      {"--rules", "FILE", "add rules, or replace rules of the same name", true},
      {"--disable", "CHANNEL", "switch a channel off (lips conversational punctuator regulator manipulator emotion)", true},
      {"--only", "CHANNEL", "keep only this channel (and the others given with --only)", true},
      {"--profile", "NAME|FILE", "speaker profile (default: the utterance's, else default)"},
      {"--fps", "N", "frames per second (default 25)"},
      {"--emotion", "NAME", "override the utterance's emotion (neutral anger disgust fear happiness sadness surprise)"},
      {"--intensity", "X", "override the emotion's intensity, 0..1"},
      {"--tier", "KIND=NAME", "TextGrid input: the tier holding the phones, words, tones or breaks", true},
  };
}

void apply_rule_options(const ParsedArgs& args, anim::AnimateOptions* o) {
  for (const auto& r : args.all("--rules")) o->rule_files.emplace_back(r);
  for (const auto& c : args.all("--disable")) o->disabled_channels.insert(c);
  for (const auto& c : args.all("--only")) o->only_channels.insert(c);
  if (auto p = args.get("--profile")) o->profile = fs::path(*p);
  if (auto f = args.get("--fps")) o->fps = to_double("--fps", *f, 1, 240);
  if (auto e = args.get("--emotion")) {
    o->input.emotion = anim::parse_emotion(*e);
    if (!o->input.emotion)
      throw UsageError{"--emotion: unknown emotion '" + *e + "' (neutral anger disgust fear happiness sadness surprise)"};
  }
  if (auto v = args.get("--intensity")) o->input.intensity = to_double("--intensity", *v, 0, 1);
  for (const auto& t : args.all("--tier")) {
    const auto eq = t.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == t.size() || !anim::is_tier_kind(t.substr(0, eq)))
      throw UsageError{"--tier: expected phones|words|tones|breaks=NAME, got '" + t + "'"};
    o->input.tiers[t.substr(0, eq)] = t.substr(eq + 1);
  }
  (void)anim::enabled_channels(*o);  // validates channel names
}

std::vector<OptionSpec> with_render_options(std::vector<OptionSpec> own) {
  std::vector<OptionSpec> common{
      {"--res", "WxH", "image size in pixels (default from the scene: 480x480)"},
      {"--spp", "N", "samples per pixel, fixed (switches adaptive sampling off unless --noise-threshold is given)"},
      {"--noise-threshold", "T", "adaptive sampling: stop each pixel at error T (relative at middle grey, weighted like the display; 0 = fixed spp; default: 0.04 for --quality final)"},
      {"--min-spp", "N", "adaptive sampling: samples before the first test (default 16)"},
      {"--max-spp", "N", "adaptive sampling: most samples a pixel takes (default 1024)"},
      {"--quality", "preview|final", "Embree BVH build quality: MEDIUM for previews, HIGH (spatial splits) for final frames"},
      {"--max-bounces", "N", "path length limit"},
      {"--subdivision", "N", "Catmull-Clark level of the skin, 0..5 (default 3)"},
      {"--seed", "N", "sampling seed (frames are a pure function of it)"},
      {"--threads", "N", "render threads (default: all cores)"},
      {"--age", "N", "the head's age in years, 20..90 (wrinkle depth, skin elasticity)"},
      {"--pose", "AU1=1,AU2=1,...", "hold one pose instead of the utterance's animation (also head_yaw=DEG ...)"},
      {"--no-displacement", "", "fine age lines as normal detail only, not displaced into the skin"},
  };
  own.insert(own.end(), common.begin(), common.end());
  for (auto& r : rule_options()) own.push_back(r);
  return own;
}

RenderJob make_render_job(const ParsedArgs& args) {
  RenderJob job;
  if (args.positional.empty()) {
    job.scene = scenes::default_scene();
  } else {
    const fs::path input = args.positional[0];
    std::error_code ec;
    if (!fs::exists(input, ec)) throw InputError(input.string() + ": no such file");
    if (input.extension() == ".utt" || anim::is_textgrid_path(input)) {
      job.scene = scenes::default_scene();
      job.scene.utterance = input;
      job.scene.output = (fs::path("out") / input.stem() / "frame.####.exr").string();
    } else {
      job.scene = scenes::load_scene(input);
    }
  }
  scenes::SceneDesc& s = job.scene;
  if (auto v = args.get("--res")) {
    const Resolution r = to_resolution("--res", *v);
    s.width = r.width;
    s.height = r.height;
  }
  if (auto v = args.get("--spp")) s.spp = to_int("--spp", *v, 1, 1 << 20);
  if (auto v = args.get("--max-bounces")) s.max_bounces = to_int("--max-bounces", *v, 1, 1024);
  if (auto v = args.get("--subdivision")) s.subdivision = to_int("--subdivision", *v, 0, 5);
  if (auto v = args.get("--seed")) s.seed = static_cast<std::uint64_t>(to_int("--seed", *v, 0, 2147483647));
  if (auto v = args.get("--age")) s.head.age = static_cast<float>(to_double("--age", *v, 20, 90));
  if (auto v = args.get("--quality")) {
    if (*v != "preview" && *v != "final") throw UsageError{"--quality: '" + *v + "' is not preview or final"};
    s.final_quality = *v == "final";
  }
  if (auto v = args.get("--noise-threshold"))
    s.noise_threshold = static_cast<float>(to_double("--noise-threshold", *v, 0, 1));
  else if (args.has("--spp"))
    s.noise_threshold = 0.f;  // an explicit sample count on the command line means fixed spp
  if (auto v = args.get("--min-spp")) s.min_spp = to_int("--min-spp", *v, 1, 1 << 20);
  if (auto v = args.get("--max-spp")) s.max_spp = to_int("--max-spp", *v, 1, 1 << 20);
  if (!s.noise_threshold) s.noise_threshold = s.final_quality ? scenes::kFinalNoiseThreshold : 0.f;
  if (*s.noise_threshold > 0.f && s.min_spp > s.max_spp)
    throw UsageError{"adaptive sampling: min_spp " + std::to_string(s.min_spp) + " is above max_spp " +
                     std::to_string(s.max_spp)};
  if (auto v = args.get("--threads")) job.threads = to_int("--threads", *v, 1, 1024);
  apply_rule_options(args, &job.shot.animate);
  if (args.get("--fps")) s.fps = job.shot.animate.fps;
  job.shot.displace_fine_lines = !args.has("--no-displacement");
  if (auto v = args.get("--pose")) {
    job.shot.pose = parse_pose(*v);
    job.pose_text = *v;
  }
  return job;
}

render::RenderSettings RenderJob::render_settings(int frame) const {
  render::RenderSettings r;
  r.width = scene.width;
  r.height = scene.height;
  const float threshold = scene.noise_threshold.value_or(0.f);
  r.noise_threshold = threshold;
  r.spp = threshold > 0.f ? scene.max_spp : scene.spp;
  r.min_spp = scene.min_spp;
  r.max_bounces = scene.max_bounces;
  r.seed = scene.seed;
  r.frame = frame;
  r.threads = threads;
  r.final_quality = scene.final_quality;
  return r;
}

namespace {

// FNV-1a, 64 bit: a stable digest (not for security) of the settings text.
struct Digest {
  std::uint64_t h = 1469598103934665603ull;
  void add(const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  }
  void add(const std::string& s) {
    add(s.data(), s.size());
    add("\n", 1);
  }
  template <class T>
  void add_pod(const T& v) { add(&v, sizeof v); }
};

}  // namespace

std::string settings_fingerprint(const Shot& shot, const RenderJob& job) {
  Digest d;
  const scenes::SceneDesc& s = job.scene;
  d.add(std::string("mien ") + version());
  for (const auto& f : shot.animation().tracks.frames) d.add_pod(f);
  d.add(job.pose_text);
  d.add_pod(job.shot.displace_fine_lines);
  d.add_pod(s.head);
  d.add_pod(s.width);
  d.add_pod(s.height);
  d.add_pod(s.spp);
  d.add_pod(s.noise_threshold.value_or(0.f));
  d.add_pod(s.min_spp);
  d.add_pod(s.max_spp);
  d.add_pod(s.seed);
  d.add_pod(s.max_bounces);
  d.add_pod(s.subdivision);
  d.add_pod(s.final_quality);
  d.add_pod(s.fps);
  const render::Scene rs = [&] {
    render::Scene copy = shot.render_scene();
    copy.meshes.clear();
    return copy;
  }();
  d.add_pod(rs.camera);
  for (const auto& l : rs.lights) d.add_pod(l);
  d.add_pod(rs.environment.zenith);
  d.add_pod(rs.environment.horizon);
  d.add_pod(rs.environment.ground);
  d.add_pod(rs.environment.intensity);
  d.add(rs.environment.latlong_exr.string());
  // The data tables that shape the face and the skin (muscles, springs, wrinkles, materials).
  for (const char* dir : {"tables", "materials", "head"}) {
    std::error_code ec;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(data_dir() / dir, ec))
      if (e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      d.add(f.filename().string());
      d.add(read_text_file(f));
    }
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016" PRIx64, d.h);
  return hex;
}

void annotate(render::Image& image, const Shot& shot, const RenderJob& job, int frame, const std::string& fingerprint,
              const std::string& ocio_config) {
  namespace meta = render::meta;
  // The renderer has written the render's own facts (seed, spp, frame, version, colour space...).
  image.fps = static_cast<float>(job.scene.fps);
  if (!ocio_config.empty()) image.metadata[meta::kOcioConfig] = ocio_config;
  image.metadata[meta::kSettingsHash] = fingerprint;
  image.metadata[meta::kUtterance] = job.scene.utterance.filename().string();
  image.metadata[meta::kEmotion] = anim::to_string(shot.animation().utterance.emotion);
  char age[32];
  std::snprintf(age, sizeof age, "%g", job.scene.head.age);
  image.metadata[meta::kAge] = age;
  image.metadata[meta::kSubdivision] = std::to_string(job.scene.subdivision);
}

}  // namespace mien::cmd
