#pragma once
// The scene file (.scene): everything a shot needs besides the rules — which utterance, the
// head's parameters, camera, lights, environment, render and output settings. Plain text, one
// setting per line, `#` starts a comment; see scenes/default.scene and the README. Parsing gives
// plain data (SceneDesc); the command line may override any field; the `mien` program turns it
// into the stages' own inputs.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "surface/head_model.h"

namespace mien::scenes {

// A scene file's camera and lights, as given (cmd turns them into render::Camera / render::Light
// field by field). An unset field takes the renderer's own default: these are render::Camera's
// and render::Light's values (test SceneDefaults.DescriptionsDefaultToTheRenderersValues).
struct CameraDesc {
  glm::vec3 position{0.f, 0.f, 600.f};  // mm, head space
  glm::vec3 target{0.f};
  float focal_mm = 85.f;
  float sensor_width_mm = 36.f;
  float fstop = 0.f;             // 0 = pinhole
  float focus_distance_mm = 0.f;  // 0 = distance to target
};

struct LightDesc {
  std::string name;
  std::string shape = "rect";    // rect | disk
  glm::vec3 position{0.f};
  glm::vec3 target{0.f};
  glm::vec2 size_mm{300.f, 300.f};
  glm::vec3 colour{1.f};
  float intensity = 1.f;
};

struct EnvironmentDesc {
  std::string kind = "studio";   // studio | map
  std::filesystem::path map;     // lat-long EXR when kind == map
  float intensity = 1.f;
};

struct FrameRange {
  int first = 1, last = 1;
};

// The default final quality: adaptive sampling to this error per pixel (render/renderer.h: the
// standard error weighted like the display, the relative error at middle grey).
inline constexpr float kFinalNoiseThreshold = 0.04f;

struct SceneDesc {
  std::filesystem::path file;             // where it was read from (empty for built-ins)
  std::filesystem::path utterance;        // resolved path of the .utt
  double fps = 25.0;
  std::optional<FrameRange> frames;       // absent = every frame of the animation
  int width = 480, height = 480;
  int spp = 16;
  // Adaptive sampling: absent = by quality (final: kFinalNoiseThreshold, preview: fixed spp);
  // 0 = fixed spp; T > 0 = stop each pixel at error T (render/renderer.h), between min_spp and max_spp.
  std::optional<float> noise_threshold;
  int min_spp = 16, max_spp = 1024;
  std::uint64_t seed = 1;
  int max_bounces = 8;
  int subdivision = 3;
  bool final_quality = false;             // Embree BVH build quality HIGH (else MEDIUM)
  surface::HeadParams head;
  std::optional<CameraDesc> camera;       // absent = the default portrait camera
  std::vector<LightDesc> lights;          // empty = the default three-point studio rig
  EnvironmentDesc environment;
  std::string output = "out/julia/frame.####.exr";
  std::string display, view;              // empty = the OCIO config's defaults
  int display_line = 0, view_line = 0;    // where the scene set them (for errors), 0 = not set
  std::vector<std::filesystem::path> rules;  // extra rule files, in order
  std::string profile;                    // speaker profile name or path; empty = utterance's
};

// Parses scene text; relative paths are resolved against `base_dir` (utterance, rules, map)
// and then against mien's data folder. Throws InputError(file, line, what, column).
SceneDesc parse_scene(std::string_view text, const std::string& filename,
                      const std::filesystem::path& base_dir);
SceneDesc load_scene(const std::filesystem::path& path);
// The built-in default scene (scenes/default.scene in mien's data folder).
SceneDesc default_scene();

// Expands an output pattern's frame number: "####" (any run of #) or printf-style "%04d".
// Throws InputError when the pattern has no frame field.
std::string expand_frame_pattern(const std::string& pattern, int frame);

}  // namespace mien::scenes
