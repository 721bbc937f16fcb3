// mien expressions: the animator's review sheet. Renders the neutral face, the six emotions of
// the rules and every AU of the target table (scenes/tables/au_targets.tsv) as held poses through
// the muscles and springs, each with the same close-up camera, lights and sampling, into one
// labelled contact sheet (EXR + PNG preview), and writes expressions.json: per cell its AUs, its
// landmark measures and physical checks; per target row the measured value at intensity 1.0 beside
// the target range and its source.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "anim/expressions.h"
#include "anim/face_rig.h"
#include "anim/muscles.h"
#include "cmd/commands.h"
#include "cmd/job.h"
#include "cmd/options.h"
#include "cmd/shot.h"
#include "core/error.h"
#include "core/files.h"
#include "core/progress.h"
#include "render/bitmap_font.h"
#include "render/colour.h"
#include "render/film.h"
#include "render/preview.h"
#include "render/renderer.h"
#include "render/studio.h"
#include "scenes/head_generator.h"

namespace mien::cmd {

namespace fs = std::filesystem;

namespace {

const CommandSpec kSpec{
    "expressions",
    "mien expressions [options]",
    "Renders the neutral face, the six emotions (the rules' prototypes) and every action unit of\n"
    "scenes/tables/au_targets.tsv as held poses into one labelled contact sheet, DIR/expressions.exr\n"
    "(ACEScg) and DIR/expressions.png, with the same camera, lights and sampling in every cell, and\n"
    "writes DIR/expressions.json: each cell's AUs, landmark measures and physical checks, and each\n"
    "target row's measured value at intensity 1.0 beside its range and source.",
    {
        {"-o|--output", "DIR", "output folder (default out/expressions)"},
        {"--age", "N", "the head's age in years, 20..90 (default 35)"},
        {"--intensity", "X", "intensity of the emotions and AUs in the cells, 0..1 (default 1)"},
        {"--res", "WxH", "size of one cell in pixels (default 240x240)"},
        {"--spp", "N", "samples per pixel (default 16)"},
        {"--columns", "N", "cells per row (default 8)"},
        {"--seed", "N", "sampling seed"},
        {"--threads", "N", "render threads (default: all cores)"},
        {"--subdivision", "N", "Catmull-Clark level of the skin, 0..5 (default 3)"},
        {"--quality", "preview|final", "Embree BVH build quality"},
        {"--rules", "FILE", "add rules (they may redefine the emotion prototypes)", true},
        {"--quiet", "", "print no progress"},
    },
    0};

struct Cell {
  std::string label, kind;  // kind: neutral | emotion | au
  anim::FacePose pose;
};

std::string au_label(const anim::FacePose& p) {
  std::string s;
  for (int au = 1; au < anim::kMaxAu; ++au)
    if (p.au[au] > 0.f) s += (s.empty() ? "" : "+") + std::to_string(au);
  return s.empty() ? "-" : s;
}

nlohmann::ordered_json aus_json(const anim::FacePose& p) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (int au = 1; au < anim::kMaxAu; ++au)
    if (p.au[au] > 0.f) j["AU" + std::to_string(au)] = std::round(p.au[au] * 1e4) / 1e4;
  return j;
}

double round3(double v) { return std::round(v * 1000.0) / 1000.0; }

nlohmann::ordered_json measures_json(const anim::Measures& m) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& info : anim::measure_infos()) j[info.name] = round3(m.at(info.name));
  return j;
}

nlohmann::ordered_json plausibility_json(const anim::Plausibility& p) {
  return {{"lip_teeth_mm", round3(p.lip_teeth)},
          {"lid_eyeball_mm", round3(p.lid_eyeball)},
          {"flipped_faces", p.flipped_faces},
          {"lid_order_mm", round3(p.lid_order)},
          {"lip_order_mm", round3(p.lip_order)}};
}

// Copies a cell's rendered beauty (w x h) into the sheet's beauty at (ox, oy), keeping alpha 1.
void paste_cell(render::Image& sheet, const render::ImageLayer& beauty, int ox, int oy, int w, int h) {
  const size_t nc = beauty.channels.size();
  auto& dst = sheet.layers[0].pixels;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float* src = &beauty.pixels[(static_cast<size_t>(y) * w + x) * nc];
      float* d = &dst[(static_cast<size_t>(oy + y) * sheet.width + ox + x) * 4];
      d[0] = src[0];
      d[1] = src[1];
      d[2] = src[2];
    }
}

// The cell's label on a dark band at the bottom of the cell (an emotion's AUs beside it, when
// they fit).
void label_cell(render::Image& sheet, const Cell& c, int ox, int oy, int w, int h, int scale) {
  const int band = render::text_height(scale) + 4 * scale;
  render::fill_rect(sheet, "beauty", ox, oy + h - band, w, band, {0.005f, 0.005f, 0.006f});
  std::string text = c.label;
  for (auto& ch : text) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  render::draw_text(sheet, "beauty", ox + 2 * scale, oy + h - band + 2 * scale, scale, text, {6.f, 6.f, 6.f});
  if (c.kind == "emotion") {
    const std::string sub = au_label(c.pose);
    const int sw = render::text_width(sub, std::max(1, scale - 1));
    if (sw + text.size() * 6 * scale + 6 * scale < static_cast<size_t>(w))
      render::draw_text(sheet, "beauty", ox + w - sw - 2 * scale, oy + h - band + 2 * scale + scale,
                        std::max(1, scale - 1), sub, {2.f, 2.f, 2.f});
  }
}

// The AU target table, measured at intensity 1.0 on `head` (no rendering needed); *within
// counts the targets met.
nlohmann::ordered_json target_table(const surface::HeadModel& head, const std::vector<anim::AuTarget>& targets,
                                    int* within) {
  nlohmann::ordered_json jtargets = nlohmann::ordered_json::array();
  anim::FaceRig rig(head, anim::load_muscle_system(head));
  for (const auto& t : targets) {
    rig.reset();
    const anim::FaceFrame f = rig.solve(t.pose(1.f), 0, 0.0);
    const double v = anim::measure_face(head, rig.head_space_skin(), f.parts).at(t.measure);
    const bool ok = v >= t.lo && v <= t.hi;
    *within += ok;
    jtargets.push_back({{"aus", t.label()},
                        {"measure", t.measure},
                        {"target", {t.lo, t.hi}},
                        {"measured", round3(v)},
                        {"within", ok},
                        {"source", t.source}});
  }
  return jtargets;
}

}  // namespace

int expressions_command(const std::vector<std::string>& argv) {
  if (wants_help(argv)) {
    std::fputs(help_text(kSpec).c_str(), stdout);
    return 0;
  }
  const ParsedArgs args = parse(kSpec, argv);
  scenes::SceneDesc scene = scenes::default_scene();
  scene.width = scene.height = 240;
  scene.spp = 16;
  const fs::path dir = args.get("--output").value_or("out/expressions");
  if (auto v = args.get("--age")) scene.head.age = static_cast<float>(to_double("--age", *v, 20, 90));
  const double intensity = args.get("--intensity") ? to_double("--intensity", *args.get("--intensity"), 0, 1) : 1.0;
  if (auto v = args.get("--res")) {
    const Resolution r = to_resolution("--res", *v);
    scene.width = r.width;
    scene.height = r.height;
  }
  if (auto v = args.get("--spp")) scene.spp = to_int("--spp", *v, 1, 1 << 20);
  if (auto v = args.get("--seed")) scene.seed = static_cast<std::uint64_t>(to_int("--seed", *v, 0, 2147483647));
  if (auto v = args.get("--subdivision")) scene.subdivision = to_int("--subdivision", *v, 0, 5);
  if (auto v = args.get("--quality")) {
    if (*v != "preview" && *v != "final") throw UsageError{"--quality: '" + *v + "' is not preview or final"};
    scene.final_quality = *v == "final";
  }
  const int columns = args.get("--columns") ? to_int("--columns", *args.get("--columns"), 1, 64) : 8;
  const int threads = args.get("--threads") ? to_int("--threads", *args.get("--threads"), 1, 1024) : 0;
  std::vector<fs::path> rule_files;
  for (const auto& r : args.all("--rules")) rule_files.emplace_back(r);

  // Everything that can fail on bad input before any rendering.
  const anim::RuleSet rules = anim::load_rule_set(rule_files);
  const std::vector<anim::AuTarget> targets = anim::default_au_targets();
  const render::ColourConfig colour = render::ColourConfig::load(std::nullopt);
  const std::string display = colour.default_display(), view = colour.default_view(display);

  std::vector<Cell> cells;
  cells.push_back({"NEUTRAL", "neutral", anim::FacePose{}});
  for (const auto& e : anim::emotion_names()) cells.push_back({e, "emotion", anim::emotion_pose(rules, e, intensity)});
  for (int au : anim::target_aus(targets)) {
    anim::FacePose p;
    p.au[au] = static_cast<float>(intensity);
    cells.push_back({"AU" + std::to_string(au), "au", p});
  }
  // The first row holds the neutral face and the emotions; the AUs start on a row of their own
  // when the row has room for all seven.
  const int first_row = static_cast<int>(1 + anim::emotion_names().size());
  auto slot = [&](int i) { return columns >= first_row && i >= first_row ? i + (columns - first_row) : i; };
  const int slots = slot(static_cast<int>(cells.size()) - 1) + 1;
  const int rows = (slots + columns - 1) / columns;

  const surface::HeadModel head = scenes::generate_head(scene.head);
  // The same close-up in every cell, framed on the rest head.
  const render::Camera camera = render::face_close_up_camera(head.skin, float(scene.width) / scene.height);

  render::Image sheet;
  sheet.width = scene.width * columns;
  sheet.height = scene.height * rows;
  sheet.add_layer("beauty", {"R", "G", "B", "A"}, render::PixelType::Half)
      .pixels.assign(static_cast<size_t>(sheet.width) * sheet.height * 4, 0.f);
  for (size_t i = 3; i < sheet.layers[0].pixels.size(); i += 4) sheet.layers[0].pixels[i] = 1.f;

  install_interrupt_handler();
  Progress progress("mien expressions", static_cast<int>(cells.size()),
                    args.has("--quiet") ? Progress::Mode::Quiet : Progress::Mode::Auto);
  nlohmann::ordered_json jcells = nlohmann::ordered_json::array();
  const int scale = std::max(1, scene.height / 110);
  for (size_t i = 0; i < cells.size(); ++i) {
    if (interrupted()) throw Interrupted{};
    const Cell& c = cells[i];
    ShotOptions so;
    so.animate.rule_files = rule_files;
    so.pose = c.pose;
    Shot shot(scene, so);
    const ShotFrame& f = shot.advance_to(1);
    const anim::Measures m = anim::measure_face(shot.head(), f.face.skin, f.face.parts);
    const anim::Plausibility pl = anim::plausibility(shot.head(), f.face.skin, f.face.parts);
    render::RenderSettings rs;
    rs.width = scene.width;
    rs.height = scene.height;
    rs.spp = scene.spp;
    rs.max_bounces = scene.max_bounces;
    rs.seed = scene.seed;
    rs.frame = 1;  // the same samples in every cell
    rs.threads = threads;
    rs.final_quality = scene.final_quality;
    render::Scene cell_scene = shot.render_scene();
    cell_scene.camera = camera;
    render::Image img = render::render_frame(cell_scene, rs, [&](int done, int total, double) {
      if (interrupted()) throw Interrupted{};
      progress.update(static_cast<double>(i) + double(done) / total, c.label);
    });
    const render::ImageLayer* beauty = img.find("beauty");
    if (!beauty) throw RuntimeError("the renderer gave no beauty layer");
    const int s = slot(static_cast<int>(i));
    const int ox = (s % columns) * scene.width, oy = (s / columns) * scene.height;
    paste_cell(sheet, *beauty, ox, oy, scene.width, scene.height);
    label_cell(sheet, c, ox, oy, scene.width, scene.height, scale);
    jcells.push_back({{"label", c.label},
                      {"kind", c.kind},
                      {"row", s / columns},
                      {"column", s % columns},
                      {"aus", aus_json(c.pose)},
                      {"measures", measures_json(m)},
                      {"plausibility", plausibility_json(pl)}});
  }

  // The target table, measured at intensity 1.0 on the same head (no rendering needed).
  int within = 0;
  const nlohmann::ordered_json jtargets = target_table(head, targets, &within);
  progress.finish(std::to_string(cells.size()) + " cells, " + std::to_string(within) + " of " +
                  std::to_string(targets.size()) + " AU targets met -> " + dir.string());
  nlohmann::ordered_json units = nlohmann::ordered_json::object();
  for (const auto& info : anim::measure_infos()) units[info.name] = info.unit + ": " + info.meaning;
  nlohmann::ordered_json j;
  j["mien_expressions"] = 1;
  j["version"] = version();
  j["age"] = scene.head.age;
  j["intensity"] = intensity;
  j["cell"] = {scene.width, scene.height};
  j["columns"] = columns;
  j["rows"] = rows;
  j["spp"] = scene.spp;
  j["measures"] = units;
  j["cells"] = jcells;
  j["targets"] = jtargets;

  sheet.metadata[render::meta::kVersion] = version();
  sheet.metadata[render::meta::kColourSpace] = render::meta::kSceneLinear;
  sheet.metadata[render::meta::kContactSheet] = "expressions";
  char age[32];
  std::snprintf(age, sizeof age, "%g", scene.head.age);
  sheet.metadata[render::meta::kAge] = age;
  sheet.metadata[render::meta::kSamples] = std::to_string(scene.spp);
  if (interrupted()) throw Interrupted{};
  fs::create_directories(dir);
  render::write_png_preview(dir / "expressions.png", sheet, colour, display, view);
  render::write_exr(dir / "expressions.exr", sheet);
  write_file_atomic(dir / "expressions.json", j.dump(2) + "\n");
  return 0;
}

}  // namespace mien::cmd
