// libFuzzer target for every parser of mien's inputs: each line-based text format, the materials
// JSON and the EXR metadata reader that resume uses. One binary; the format is chosen by
// MIEN_FUZZ_FORMAT (see kFormats). Bad input may only end in mien::InputError (a file, line,
// column and message) or, for the EXR reader, a "no" (false); any other exception, a crash, a
// leak, a hang or undefined behaviour is a bug that libFuzzer reports (scripts/fuzz runs them).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "anim/expressions.h"
#include "anim/festival.h"
#include "anim/muscles.h"
#include "anim/neck.h"
#include "anim/pose_limits.h"
#include "anim/profile.h"
#include "anim/rules.h"
#include "anim/springs.h"
#include "anim/textgrid.h"
#include "anim/utterance.h"
#include "core/error.h"
#include "core/files.h"
#include "core/text.h"
#include "render/film.h"
#include "render/fine_lines.h"
#include "render/materials.h"
#include "render/skin_ageing.h"
#include "scenes/head_ageing.h"
#include "scenes/head_anthropometry.h"
#include "scenes/head_generator.h"
#include "scenes/head_sculpt.h"
#include "scenes/scene_file.h"
#include "surface/wrinkles.h"

namespace fs = std::filesystem;
using namespace mien;

namespace {

// Where the materials and EXR targets write each input (their readers take a path).
fs::path scratch_file(const char* ext) {
  static const fs::path dir = [] {
    const char* shm = "/dev/shm";
    fs::path d = fs::path(fs::exists(shm) ? shm : fs::temp_directory_path().c_str()) /
                 ("mien_fuzz." + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir / (std::string("input") + ext);
}

void write_bytes(const fs::path& p, std::string_view bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// The muscle target's input: muscles.tsv, then optionally '\f' au_muscles.tsv, '\f' muscle_links.tsv.
void muscles(std::string_view in) {
  static const surface::HeadModel head = scenes::generate_head({});
  std::string part[3];
  for (int k = 0; k < 3; ++k) {
    const size_t ff = k < 2 ? in.find('\f') : std::string_view::npos;
    part[k] = std::string(in.substr(0, ff));
    if (ff == std::string_view::npos) break;
    in.remove_prefix(ff + 1);
  }
  (void)anim::parse_muscle_system(head, part[0], part[1], part[2], "m.tsv", "a.tsv", "l.tsv");
}

void exr(std::string_view in) {
  const fs::path p = scratch_file(".exr");
  write_bytes(p, in);
  // What resume asks of a frame (cmd/render_command.cpp): complete, and current.
  (void)render::exr_is_current(p, {{"mien/settings_hash", "x"}, {"mien/frame", "1"}});
  if (render::exr_is_complete(p)) (void)render::read_exr_metadata(p);
}

void materials(std::string_view in) {
  const fs::path p = scratch_file(".json");
  write_bytes(p, in);
  render::MaterialTable table;
  render::SkinParams skin;
  render::load_materials(p, &table, &skin);
}

struct Format {
  const char* name;
  void (*run)(std::string_view text);
};

const Format kFormats[] = {
    {"utterance", [](std::string_view t) { (void)anim::parse_utterance(t, "f.utt"); }},
    {"rules",
     [](std::string_view t) {
       anim::RuleSet set;
       anim::parse_rules_into(set, t, "f.rules");
     }},
    {"profile", [](std::string_view t) { (void)anim::parse_profile(t, "f.profile"); }},
    {"scene", [](std::string_view t) { (void)scenes::parse_scene(t, "f.scene", data_dir()); }},
    {"textgrid", [](std::string_view t) { (void)anim::parse_textgrid(t, "f.TextGrid"); }},
    {"textgrid_sidecar",
     [](std::string_view t) {
       anim::TextGridSettings s;
       anim::parse_textgrid_sidecar(t, "f.mien", &s);
     }},
    {"festival", [](std::string_view t) { (void)anim::parse_festival_dump(t, "f.dump"); }},
    {"springs", [](std::string_view t) { (void)anim::parse_spring_params(std::string(t), "springs.tsv"); }},
    {"muscles", muscles},
    {"au_targets", [](std::string_view t) { (void)anim::parse_au_targets(std::string(t), "au_targets.tsv"); }},
    {"wrinkles", [](std::string_view t) { (void)surface::WrinkleParams::parse(t, "wrinkles.txt"); }},
    {"fine_lines", [](std::string_view t) { (void)render::FineLineTable::parse(t, "fine_lines.txt"); }},
    {"skin_ageing", [](std::string_view t) { (void)render::SkinAgeing::parse(t, "skin_ageing.txt"); }},
    {"anthropometry", [](std::string_view t) { (void)scenes::parse_anthropometry(std::string(t), "a.tsv"); }},
    {"sculpt", [](std::string_view t) { (void)scenes::parse_sculpt(std::string(t), "sculpt.tsv"); }},
    {"ageing", [](std::string_view t) { (void)scenes::SoftTissueAgeing::parse(t, "ageing.tsv"); }},
    {"neck", [](std::string_view t) { (void)anim::parse_neck_params(std::string(t), "neck.tsv"); }},
    {"pose_limits", [](std::string_view t) { (void)anim::parse_pose_limits(t, "pose_limits.tsv"); }},
    {"materials", materials},
    {"exr", exr},
};

const Format* g_format = nullptr;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* want = std::getenv("MIEN_FUZZ_FORMAT");
  for (const Format& f : kFormats)
    if (want && std::strcmp(want, f.name) == 0) g_format = &f;
  if (!g_format) {
    std::fprintf(stderr, "mien_fuzz: set MIEN_FUZZ_FORMAT to one of:");
    for (const Format& f : kFormats) std::fprintf(stderr, " %s", f.name);
    std::fprintf(stderr, "\n");
    std::exit(2);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    // Files reach every text reader through read_text_file's UTF-8 check; so do fuzzed inputs
    // (TextGrids and EXRs are read as bytes).
    const bool binary = std::strcmp(g_format->name, "textgrid") == 0 || std::strcmp(g_format->name, "exr") == 0 ||
                        std::strcmp(g_format->name, "materials") == 0;
    if (!binary) {
      if (utf8_error_offset(bytes) != std::string_view::npos) return 0;  // read_text_file's InputError
      g_format->run(bytes);
    } else {
      g_format->run(bytes);
    }
  } catch (const InputError&) {
    // the one accepted outcome for bad input
  }
  return 0;
}
