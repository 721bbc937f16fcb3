#include "anim/face_rig.h"
#include "anim/expressions.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <set>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "core/error.h"
#include "core/math.h"
#include "scenes/head_generator.h"
#include "surface/mesh_io.h"
#include "core/files.h"

#include <filesystem>
#include <unistd.h>

namespace mien::anim {
namespace {

struct Fixture {
  surface::HeadModel head = scenes::generate_head({});
  MuscleSystem muscles = load_muscle_system(head);
  std::vector<int> mirror = scenes::mirror_map(head.skin);
};

Fixture& fx() {
  static Fixture f;
  return f;
}

// Head-space displacement of a landmark after solving `pose` from rest.
struct Solved {
  std::vector<glm::vec3> skin;
  FaceFrame frame;
  RelaxStats relax;
  glm::vec3 d(const std::string& lm) const {
    const int v = fx().head.skin.landmark(lm);
    return skin[v] - fx().head.skin.points[v];
  }
  glm::vec3 p(const std::string& lm) const { return skin[fx().head.skin.landmark(lm)]; }
};

Solved solve_pose(const FacePose& pose) {
  FaceRig rig(fx().head, fx().muscles);
  Solved s;
  s.frame = rig.solve(pose, 0, 0.0);
  s.skin = rig.head_space_skin();
  s.relax = rig.last_timings().relax;
  return s;
}

Solved solve_au(int au, float intensity = 1.f) {
  FacePose p;
  p.au[au] = intensity;
  return solve_pose(p);
}

TEST(FaceRig, RestPoseIsReproducedExactly) {
  FaceRig rig(fx().head, fx().muscles);
  const FaceFrame f = rig.solve(FacePose{}, 0, 0.0);
  EXPECT_TRUE(f.skin == fx().head.skin.points);
  FacePose smile;
  smile.au[12] = 1.f;
  rig.solve(smile, 1, 0.04);
  const FaceFrame back = rig.solve(FacePose{}, 2, 0.08);
  EXPECT_TRUE(back.skin == fx().head.skin.points);
  for (size_t i = 0; i < fx().head.parts.size(); ++i) EXPECT_TRUE(back.parts[i] == fx().head.parts[i].mesh.points);
}

TEST(FaceRig, BrowActionUnits) {
  const Solved au1 = solve_au(1), au2 = solve_au(2), au4 = solve_au(4);
  EXPECT_GT(au1.d("brow_l.inner").y, 4.f);                       // inner brows up
  EXPECT_GT(au1.d("brow_l.inner").y, 2.f * au1.d("brow_l.outer").y);
  EXPECT_GT(au2.d("brow_l.outer").y, 3.5f);                      // outer brows up
  EXPECT_GT(au2.d("brow_l.outer").y, 2.f * au2.d("brow_l.inner").y);
  EXPECT_LT(au4.d("brow_l.inner").y, -1.f);                      // down ...
  EXPECT_LT(au4.d("brow_l.inner").x, -2.f);                      // ... and together
  EXPECT_GT(au4.d("brow_r.inner").x, 2.f);
}

TEST(FaceRig, EyeActionUnits) {
  const auto& m = fx().head.skin;
  const float open = glm::length(m.points[m.landmark("eye_l.upper_lid")] - m.points[m.landmark("eye_l.lower_lid")]);
  ASSERT_GT(open, 7.f);
  const Solved blink = solve_au(45);
  EXPECT_LT(glm::length(blink.p("eye_l.upper_lid") - blink.p("eye_l.lower_lid")), 1.0f);  // margins meet
  EXPECT_LT(glm::length(blink.p("eye_r.upper_lid") - blink.p("eye_r.lower_lid")), 1.0f);
  EXPECT_GE(blink.p("eye_l.upper_lid").y, blink.p("eye_l.lower_lid").y);                // without crossing
  const Solved au5 = solve_au(5);
  EXPECT_GT(au5.d("eye_l.upper_lid").y, 1.5f);
  const Solved au7 = solve_au(7);
  EXPECT_LT(au7.d("eye_l.upper_lid").y, -0.3f);  // the lid tightener: the upper lid a little down ...
  EXPECT_GT(au7.d("eye_l.lower_lid").y, 1.f);    // ... the lower lid up
  // AU6 raises the cheek under the eye.
  const Solved au6 = solve_au(6);
  const auto* ring = m.find_loop("eye_l.ring4");
  float rise = 0.f;
  int n = 0;
  for (int v : ring->vertices)
    if (m.points[v].y < m.points[m.landmark("eye_l.lower_lid")].y) { rise += au6.skin[v].y - m.points[v].y; ++n; }
  EXPECT_GT(rise / n, 0.5f);
}

// A blink closes the lids whatever else acts on them (issue 9: "blink closure wins over lid
// raising"): the upper lid is a shell turning over the eyeball, and AU45 sets its angle to closed
// over AU5's raise, raised brows (AU1+2) pulling its skin up, and the rest of fear's or surprise's
// upper face; the rig does it itself, not only the rule engine's yield of AU5 to AU45.
TEST(FaceRig, ABlinkClosesTheLidsWhateverRaisesThem) {
  const auto& m = fx().head.skin;
  auto gap = [&](const Solved& s, const char* side) {
    return glm::length(s.p(std::string(side) + ".upper_lid") - s.p(std::string(side) + ".lower_lid"));
  };
  const float open = glm::length(m.points[m.landmark("eye_l.upper_lid")] - m.points[m.landmark("eye_l.lower_lid")]);
  const Solved plain = solve_au(45);
  struct Case { const char* what; std::vector<std::pair<int, float>> aus; };
  for (const Case& c : std::vector<Case>{{"AU5", {{5, 1.f}}},
                                         {"AU1+2", {{1, 1.f}, {2, 1.f}}},
                                         {"AU1+2+5", {{1, 1.f}, {2, 1.f}, {5, 1.f}}},
                                         {"fear", {{1, 0.9f}, {2, 0.6f}, {4, 0.5f}, {5, 1.f}, {7, 0.3f}, {20, 0.7f}, {26, 0.5f}}},
                                         {"surprise", {{1, 1.f}, {2, 1.f}, {5, 0.4f}, {26, 0.6f}}}}) {
    FacePose p;
    p.au[45] = 1.f;
    for (auto [au, v] : c.aus) p.au[au] = v;
    const Solved s = solve_pose(p);
    for (const char* side : {"eye_l", "eye_r"}) {
      std::printf("blink over %-9s %s: %.2f mm of %.2f (blink alone %.2f)\n", c.what, side, gap(s, side), open, gap(plain, side));
      EXPECT_LT(gap(s, side), 0.1f * open) << c.what << " " << side;
      EXPECT_LT(gap(s, side), gap(plain, side) + 0.3f) << c.what << " " << side;
      EXPECT_GE(s.p(std::string(side) + ".upper_lid").y, s.p(std::string(side) + ".lower_lid").y) << c.what;
    }
  }
  // Without the blink, AU5 still raises the lid over the raised brows (the precedence is the blink's only).
  FacePose raised;
  raised.au[1] = raised.au[2] = raised.au[5] = 1.f;
  EXPECT_GT(gap(solve_pose(raised), "eye_l"), open + 1.5f);
}

// The closed lids meet at the canthi: beside each corner the upper margin comes down to the
// corner's height and no further (anim/muscles.cpp, up_down_at_corner), so no skin turns over in
// a blink or a lid droop, on heads of either sex and several individuals. Before, the margins met
// at the open eye's meeting line everywhere and the default head turned two faces over at the
// inner canthi; measured on the corner's angle instead of its height, a female head (seed 2)
// still turned two over at the outer canthi, which lie close to the lid's axis.
TEST(FaceRig, ClosingLidsTurnNoSkinOverAtTheCanthi) {
  for (float sex : {0.f, 1.f})
    for (unsigned seed : {1u, 2u, 3u}) {
      surface::HeadParams hp;
      hp.sex = sex;
      hp.seed = seed;
      const surface::HeadModel head = scenes::generate_head(hp);
      FaceRig rig(head, load_muscle_system(head));
      for (int au : {45, 43}) {
        FacePose p;
        p.au[au] = 1.f;
        rig.reset();
        const FaceFrame f = rig.solve(p, 0, 0.0);
        EXPECT_EQ(plausibility(head, rig.head_space_skin(), f.parts).flipped_faces, 0)
            << "AU" << au << " sex " << sex << " seed " << seed;
      }
    }
}

TEST(FaceRig, MouthAndNoseActionUnits) {
  const Solved au9 = solve_au(9), au10 = solve_au(10), au12 = solve_au(12), au15 = solve_au(15), au16 = solve_au(16),
               au17 = solve_au(17), au18 = solve_au(18), au20 = solve_au(20);
  EXPECT_GT(au9.d("nose.wing_l").y, 3.f);                     // nose wings up
  EXPECT_GT(au10.d("lip.upper_mid").y, 3.f);                  // upper lip up
  EXPECT_LT(std::fabs(au10.d("lip.lower_mid").y), 0.5f);      // ... the lower lip stays
  EXPECT_GT(au12.d("mouth.corner_l").y, 4.f);                 // corners up ...
  EXPECT_GT(au12.d("mouth.corner_l").x, 3.f);                 // ... and out
  EXPECT_LT(au12.d("mouth.corner_r").x, -3.f);
  EXPECT_LT(au15.d("mouth.corner_l").y, -3.f);                // corners down
  EXPECT_LT(au16.d("lip.lower_mid").y, -3.f);                 // lower lip down
  EXPECT_GT(au17.d("chin").y, 1.f);                           // chin up
  EXPECT_GT(au18.d("lip.upper_mid").z, 2.f);                  // pucker: lips forward ...
  EXPECT_LT(au18.d("mouth.corner_l").x, -0.5f);               // ... corners in
  EXPECT_GT(au20.d("mouth.corner_l").x, 2.5f);                // stretched sideways
}

TEST(FaceRig, JawDropOpensTheMouthAndMovesTheLowerTeeth) {
  const Solved au26 = solve_au(26);
  EXPECT_LT(au26.d("chin").y, -10.f);
  EXPECT_LT(au26.d("lip.lower_mid").y, -10.f);
  EXPECT_LT(std::fabs(au26.d("lip.upper_mid").y), 1.f);
  EXPECT_GT(au26.p("lip.upper_mid").y - au26.p("lip.lower_mid").y, 10.f);
  const auto& parts = fx().head.parts;
  for (size_t i = 0; i < parts.size(); ++i) {
    const float dy = au26.frame.parts[i][0].y - parts[i].mesh.points[0].y;
    if (parts[i].mesh.name == "teeth_lower" || parts[i].mesh.name == "tongue") {
      EXPECT_LT(dy, -3.f) << parts[i].mesh.name;
    }
    if (parts[i].mesh.name == "teeth_upper") {
      EXPECT_EQ(dy, 0.f);
    }
  }
}

TEST(FaceRig, LipsMeetForBilabialsAndPartForVowels) {
  FacePose vowel;
  vowel.au[26] = 0.5f;
  vowel.au[25] = 0.4f;
  const Solved open = solve_pose(vowel);
  EXPECT_GT(open.p("lip.upper_mid").y - open.p("lip.lower_mid").y, 8.f);
  // "p" between vowels: the default rules give AU24 0.55 + AU23 0.25 while the jaw is still a
  // little open from the neighbouring vowels.
  FacePose p;
  p.au[26] = 0.3f;
  p.au[24] = 0.55f;
  p.au[23] = 0.25f;
  const Solved closed = solve_pose(p);
  const float gap = closed.p("lip.upper_mid").y - closed.p("lip.lower_mid").y;
  EXPECT_LT(gap, 1.f);
  EXPECT_GE(gap, 0.f);
}

TEST(FaceRig, ContactPairsKeepUpperAboveLowerOnEveryHead) {
  for (unsigned seed : {2u, 13u, 40u}) {
    surface::HeadParams hp;
    hp.seed = seed;
    hp.sex = seed % 2 ? 1.f : 0.f;
    hp.age = 20.f + 1.5f * static_cast<float>(seed);
    const surface::HeadModel head = scenes::generate_head(hp);
    FaceRig rig(head, load_muscle_system(head));
    ASSERT_GT(rig.pair_contacts().size(), 40u);
    for (const auto& pc : rig.pair_contacts()) EXPECT_GT(head.skin.points[pc.upper].y, head.skin.points[pc.lower].y) << seed;
    FacePose p;
    p.au[26] = 0.3f;
    p.au[24] = 0.55f;
    p.au[23] = 0.25f;
    p.au[45] = 1.f;
    rig.solve(p, 0, 0.0);
    const auto& s = rig.head_space_skin();
    for (const auto& pc : rig.pair_contacts()) EXPECT_GE(s[pc.upper].y - s[pc.lower].y, -1e-2f) << seed;
    EXPECT_LT(s[head.skin.landmark("lip.upper_mid")].y - s[head.skin.landmark("lip.lower_mid")].y, 2.5f) << seed;
  }
}

float asymmetry(const std::vector<glm::vec3>& s) {
  const auto& mirror = fx().mirror;
  float worst = 0.f;
  for (size_t v = 0; v < s.size(); ++v) {
    const glm::vec3 m = s[mirror[v]];
    worst = std::max(worst, glm::length(s[v] - glm::vec3(-m.x, m.y, m.z)));
  }
  return worst;
}

TEST(FaceRig, SymmetricActivationsStaySymmetric) {
  for (int au : {1, 2, 4, 6, 9, 10, 12, 15, 17, 18, 20, 22, 23, 24, 26, 45}) {
    const Solved s = solve_au(au);
    EXPECT_LT(asymmetry(s.skin), 0.05f) << "AU" << au;
  }
}

TEST(FaceRig, LinkedMusclesMoveTogetherByTheTablesAmount) {
  const auto& ms = fx().muscles;
  const int cl = ms.find("corrugator_l"), cr = ms.find("corrugator_r"), pr = ms.find("procerus");
  ASSERT_GE(cl, 0);
  std::vector<float> a(ms.muscles.size(), 0.f);
  a[cl] = 1.f;
  const auto linked = ms.apply_links(a);
  EXPECT_FLOAT_EQ(linked[cl], 1.f);
  EXPECT_FLOAT_EQ(linked[cr], 0.8f);
  EXPECT_FLOAT_EQ(linked[pr], 0.5f);
  // Moved by the network, the right brow follows the left by about the link.
  FaceRig rig(fx().head, fx().muscles);
  rig.solve_activations(linked, FacePose{}, 0, 0.0);
  const auto& m = fx().head.skin;
  const float left = rig.head_space_skin()[m.landmark("brow_l.mid")].x - m.points[m.landmark("brow_l.mid")].x;
  const float right = rig.head_space_skin()[m.landmark("brow_r.mid")].x - m.points[m.landmark("brow_r.mid")].x;
  EXPECT_LT(left, -1.f);
  EXPECT_NEAR(-right / left, 0.8f, 0.12f);
  // Links cap at 1 and the AU table feeds them: AU12 also drives the orbital part (Duchenne).
  FacePose smile;
  smile.au[12] = 1.f;
  const auto act = ms.activations(smile);
  EXPECT_FLOAT_EQ(act[ms.find("zygomaticus_major_l")], 1.f);
  EXPECT_FLOAT_EQ(act[ms.find("orbicularis_oculi_orbital_l")], 0.3f);
}

// Deterministic pseudo-random numbers in [0, 1) from (frame, au).
float hashed(int frame, int au) {
  std::uint32_t h = static_cast<std::uint32_t>(frame) * 2654435761u ^ static_cast<std::uint32_t>(au) * 40503u;
  h ^= h >> 15;
  h *= 2246822519u;
  h ^= h >> 13;
  return static_cast<float>(h & 0xffffff) / 16777216.f;
}

void expect_sane(const FaceRig& rig, const std::string& what) {
  const auto& s = rig.head_space_skin();
  const auto& rest = fx().head.skin.points;
  float worst = 0.f;
  for (size_t v = 0; v < s.size(); ++v) {
    ASSERT_TRUE(std::isfinite(s[v].x) && std::isfinite(s[v].y) && std::isfinite(s[v].z)) << what;
    worst = std::max(worst, glm::length(s[v] - rest[v]));
  }
  EXPECT_LT(worst, 60.f) << what;
  for (const auto& pc : rig.pair_contacts()) EXPECT_GE(s[pc.upper].y - s[pc.lower].y, -1e-2f) << what;
  for (const auto& sc : rig.eye_contacts())
    for (int v : sc.nodes) EXPECT_GE(glm::length(s[v] - sc.center), sc.radius - 1e-2f) << what;
}

TEST(FaceRig, StableForEveryActionUnitAtFullIntensityAndAllTogether) {
  FaceRig rig(fx().head, fx().muscles);
  for (int au = 1; au < kMaxAu; ++au) {
    if (fx().muscles.au_table[au].empty()) continue;
    FacePose p;
    p.au[au] = 1.f;
    rig.reset();
    rig.solve(p, 0, 0.0);
    EXPECT_TRUE(rig.last_timings().relax.converged) << "AU" << au;
    expect_sane(rig, "AU" + std::to_string(au));
  }
  FacePose all;
  for (int au = 1; au < kMaxAu; ++au) all.au[au] = 1.f;
  rig.reset();
  rig.solve(all, 0, 0.0);
  expect_sane(rig, "all AUs");
}

TEST(FaceRig, StableUnderRapidlyChangingInput) {
  FaceRig rig(fx().head, fx().muscles);
  for (int f = 0; f < 24; ++f) {
    FacePose p;
    for (int au = 1; au < kMaxAu; ++au) p.au[au] = hashed(f, au) < 0.3f ? hashed(f + 100, au) : 0.f;
    p.head_yaw_deg = 30.f * (hashed(f, 0) - 0.5f);
    rig.solve(p, f, f / 25.0);
    expect_sane(rig, "frame " + std::to_string(f));
  }
  // Garbage in (NaN, out of range) does not poison the state.
  FacePose bad;
  bad.au[12] = std::nanf("");
  bad.au[26] = 7.f;
  bad.head_yaw_deg = std::nanf("");
  const FaceFrame f = rig.solve(bad, 99, 4.0);
  expect_sane(rig, "bad input");
  for (const auto& p : f.skin) ASSERT_TRUE(std::isfinite(p.x));
}

TEST(FaceRig, RelaxationConvergesAndRestartsFromThePreviousFrame) {
  FaceRig rig(fx().head, fx().muscles);
  FacePose p;
  p.au[12] = 1.f;
  rig.solve(p, 0, 0.0);
  const RelaxStats first = rig.last_timings().relax;
  std::printf("AU12 from rest: %d iterations\n", first.iterations);
  EXPECT_TRUE(first.converged);
  EXPECT_LT(first.max_force, 1e-3f * first.force_scale + 1e-9f);
  const auto before = rig.head_space_skin();
  rig.solve(p, 1, 0.04);
  const RelaxStats again = rig.last_timings().relax;
  EXPECT_TRUE(again.converged);
  EXPECT_LT(again.iterations, first.iterations / 4);
  float moved = 0.f;
  for (size_t v = 0; v < before.size(); ++v) moved = std::max(moved, glm::length(before[v] - rig.head_space_skin()[v]));
  EXPECT_LT(moved, 0.05f);
}

TEST(FaceRig, HeadTurnAndGazeAreRigid) {
  FacePose p;
  p.head_yaw_deg = 30.f;
  p.gaze_yaw_deg = 20.f;
  FaceRig rig(fx().head, fx().muscles);
  const FaceFrame f = rig.solve(p, 0, 0.0);
  const auto& m = fx().head.skin;
  EXPECT_GT(f.skin[m.landmark("nose.tip")].x, 30.f);  // turned to the head's left
  for (int v : m.find_loop("neck.cut")->vertices) EXPECT_NEAR(glm::length(f.skin[v] - m.points[v]), 0.f, 1e-3f);
  // Eyes: the pupil turns by head + gaze (50 degrees), the eyeball stays rigid about its centre.
  for (size_t i = 0; i < fx().head.parts.size(); ++i) {
    const auto& mesh = fx().head.parts[i].mesh;
    if (mesh.name != "eye_l") continue;
    glm::vec3 pupil(0.f);
    int n = 0;
    size_t off = 0;
    for (int fc = 0; fc < mesh.face_count(); ++fc) {
      if (mesh.face_parts[fc] == surface::Part::Pupil)
        for (int k = 0; k < mesh.face_vertex_counts[fc]; ++k) { pupil += f.parts[i][mesh.face_vertex_indices[off + k]]; ++n; }
      off += mesh.face_vertex_counts[fc];
    }
    ASSERT_GT(n, 0);
    pupil /= static_cast<float>(n);
    // Where the eye centre went with the head turn.
    const glm::vec3 np = fx().head.neck_pivot, c0 = fx().head.eye_center_l - np;
    const float t = 30.f * kPi / 180.f;
    const glm::vec3 c = np + glm::vec3(c0.x * std::cos(t) + c0.z * std::sin(t), c0.y, -c0.x * std::sin(t) + c0.z * std::cos(t));
    const glm::vec3 dir = pupil - c;
    EXPECT_NEAR(std::atan2(dir.x, dir.z) * 180.f / kPi, 50.f, 1.5f);
    for (size_t k = 0; k < mesh.points.size(); ++k)
      EXPECT_NEAR(glm::length(f.parts[i][k] - c), glm::length(mesh.points[k] - fx().head.eye_center_l), 1e-3f);
  }
}

TEST(FaceRig, FramesStreamIntoAnAnimatedUsda) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("mien_rig_usda_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  FaceRig rig(fx().head, fx().muscles);
  {
    surface::UsdaWriter w(dir / "face.usda", surface::head_meshes(fx().head), 25.0);
    for (int f = 0; f < 3; ++f) {
      FacePose p;
      p.au[26] = 0.3f * f;
      p.au[45] = f == 1 ? 1.f : 0.f;
      w.add_frame(f, frame_points(rig.solve(p, f, f / 25.0)));
    }
    w.finish();
  }
  const std::string s = read_text_file(dir / "face.usda");
  size_t meshes = 0;
  for (size_t at = 0; (at = s.find("def Mesh ", at)) != std::string::npos; ++at) ++meshes;
  EXPECT_EQ(meshes, 1 + fx().head.parts.size());
  EXPECT_NE(s.find("def Mesh \"skin\""), std::string::npos);
  EXPECT_NE(s.find("def Mesh \"teeth_lower\""), std::string::npos);
  EXPECT_NE(s.find("endTimeCode = 2"), std::string::npos);
  // Per-frame OBJ and the head export.
  FacePose smile;
  smile.au[12] = 1.f;
  write_frame_obj(dir / "f0001.obj", fx().head, rig.solve(smile, 3, 0.12));
  EXPECT_TRUE(fs::exists(dir / "f0001.obj"));
  EXPECT_TRUE(fs::exists(dir / "f0001.creases.txt"));
  surface::write_head_files(dir / "head.obj", fx().head);
  for (const char* f : {"head.obj", "head.creases.txt", "head.usda"}) EXPECT_TRUE(fs::exists(dir / f)) << f;
  FaceFrame wrong;
  EXPECT_THROW(write_frame_obj(dir / "x.obj", fx().head, wrong), std::invalid_argument);
  fs::remove_all(dir);
}

TEST(Muscles, EverySixForceTypeIsUsedAndEveryReferenceMuscleExists) {
  const auto& ms = fx().muscles;
  std::set<ForceType> types;
  for (const auto& m : ms.muscles)
    for (const auto& c : m.components) types.insert(c.type);
  EXPECT_EQ(types.size(), 6u);
  for (const char* base : {"frontalis_medial", "frontalis_lateral", "corrugator", "orbicularis_oculi_orbital",
                           "orbicularis_oculi_palpebral", "levator_palpebrae", "levator_labii_superioris",
                           "levator_labii_alaeque_nasi", "zygomaticus_major", "zygomaticus_minor", "risorius",
                           "buccinator", "depressor_anguli_oris", "depressor_labii_inferioris", "mentalis", "platysma"}) {
    EXPECT_GE(ms.find(std::string(base) + "_l"), 0) << base;
    EXPECT_GE(ms.find(std::string(base) + "_r"), 0) << base;
  }
  for (const char* mid : {"procerus", "orbicularis_oris", "jaw"}) EXPECT_GE(ms.find(mid), 0) << mid;
  // A complex muscle gathers several fields under one activation.
  const auto& orbital = ms.muscles[ms.find("orbicularis_oculi_orbital_l")];
  ASSERT_EQ(orbital.components.size(), 2u);
  EXPECT_EQ(orbital.components[0].type, ForceType::Sphincter);
  EXPECT_EQ(orbital.components[1].type, ForceType::Sheet);
  for (const auto& m : ms.muscles) {
    size_t n = 0;
    for (const auto& c : m.components) n += c.nodes.size();
    EXPECT_GT(n, 0u) << m.name << " reaches no vertex";
  }
}

TEST(Muscles, WatersLinearMuscleFollowsTheFormula) {
  // One linear muscle on a synthetic head: the field at a node equals K A R toward V1.
  surface::HeadModel h = fx().head;
  const std::string def = "probe M linear origin=chin+(0,0,0) insertion=chin+(0,20,0) angle=60 falloff=20 contraction=3\n";
  const MuscleSystem ms = parse_muscle_system(h, def, "", "");
  const auto& c = ms.muscles[0].components[0];
  const glm::vec3 v1 = h.skin.points[h.skin.landmark("chin")], v2 = v1 + glm::vec3(0, 20, 0);
  ASSERT_FALSE(c.nodes.empty());
  for (size_t k = 0; k < c.nodes.size(); ++k) {
    const glm::vec3 p = h.skin.points[c.nodes[k]];
    const float D = glm::length(p - v1);
    const float mu = std::acos(glm::dot(glm::normalize(v2 - v1), (p - v1) / D));
    const float pi = kPi, omega = 60.f * pi / 180.f;
    const float A = std::cos(mu / omega * pi / 2), rs = 20.f;
    const float R = D < rs ? std::cos((1 - D / rs) * pi / 2) : std::cos((D - rs) / 20.f * pi / 2);
    const glm::vec3 want = -3.f * A * R * (p - v1) / D;
    EXPECT_NEAR(glm::length(c.full[k] - want), 0.f, 1e-4f);
  }
}

TEST(Muscles, BadTablesThrowInputErrorsWithTheLine) {
  const auto& h = fx().head;
  auto line_of = [&](const std::string& m, const std::string& a, const std::string& l) {
    try {
      parse_muscle_system(h, m, a, l);
    } catch (const InputError& e) {
      return e.line();
    }
    return -1;
  };
  const std::string ok = "jaw M rotation pivot=@jaw_pivot axis=(1,0,0) angle=20 zone_center=chin zone_radii=(50,50,50)\n";
  EXPECT_EQ(line_of(ok + "x M linear origin=nowhere insertion=chin angle=30 falloff=5 contraction=1\n", "", ""), 2);
  EXPECT_EQ(line_of(ok + "x M spiral center=chin\n", "", ""), 2);
  EXPECT_EQ(line_of(ok + "x M sheet origin=chin insertion=chin+(0,9,0) width=5 reach=2 contraction=1 colour=red\n", "", ""), 2);
  EXPECT_EQ(line_of(ok, "26 jaw 0.5\n27 nosuchmuscle 1\n", ""), 2);
  EXPECT_EQ(line_of(ok, "99 jaw 0.5\n", ""), 1);
  EXPECT_EQ(line_of(ok, "26 jaw 1.5\n", ""), 1);
  EXPECT_EQ(line_of(ok + ok, "", "jaw -> jaw 0.5\n"), 1);
  EXPECT_EQ(line_of(ok, "", "jaw => jaw 0.5\n"), 1);
  // A closing lid's keys: closes= yes|no, shell= whole rings and only with closes=yes, both only on a
  // lid; a sphincter's ring= inside 0..1 and not with hole=.
  const std::string lid = "l LR rotation pivot=@eye_center_{s} axis=(1,0,0) lid=eye_{s} travel_upper=1 travel_lower=0.3 ring_falloff=1,0.9 ";
  EXPECT_EQ(line_of(ok + lid + "closes=yes shell=2\n", "", ""), -1);
  EXPECT_EQ(line_of(ok + lid + "closes=maybe\n", "", ""), 2);
  EXPECT_EQ(line_of(ok + lid + "shell=2\n", "", ""), 2);
  EXPECT_EQ(line_of(ok + lid + "closes=yes shell=1.5\n", "", ""), 2);
  EXPECT_EQ(line_of(ok + "j M rotation pivot=@jaw_pivot axis=(1,0,0) angle=5 zone_center=chin zone_radii=(9,9,9) closes=yes\n", "", ""), 2);
  const std::string sph = "s M sphincter center=lip.upper_mid lx=30 ly=20 contraction=3 ";
  EXPECT_EQ(line_of(ok + sph + "ring=0.8\n", "", ""), -1);
  EXPECT_EQ(line_of(ok + sph + "ring=1.2\n", "", ""), 2);
  EXPECT_EQ(line_of(ok + sph + "ring=0.8 hole=0.5\n", "", ""), 2);
  EXPECT_THROW(parse_spring_params("k_shell -3\n", "s.tsv"), InputError);
  EXPECT_THROW(load_muscle_system(h, {"/nonexistent/m.tsv", "/nonexistent/a.tsv", "/nonexistent/l.tsv"}), InputError);
  EXPECT_THROW(parse_spring_params("k_edge -1\n", "s.tsv"), InputError);
  EXPECT_THROW(parse_spring_params("k_edge\n", "s.tsv"), InputError);
  EXPECT_THROW(parse_spring_params("stiffness 1\n", "s.tsv"), InputError);
}

}  // namespace
}  // namespace mien::anim

namespace mien::anim {
namespace {

TEST(Muscles, ARingSphincterDrawsTheOrificeInAsAWhole) {
  // ring=: inside the ring the pull grows with the radius (uniform shortening), beyond it it fades:
  // the mouth corners come in most and straight towards the centre, the lip middle hardly moves.
  const auto& h = fx().head;
  const MuscleSystem ms = parse_muscle_system(
      h, "p M sphincter center=lip.upper_mid+(0,-2,-6) lx=34 ly=20 contraction=5 ring=0.8\n", "", "");
  ASSERT_EQ(ms.muscles.size(), 1u);
  std::vector<glm::vec3> anchor, force;
  ms.displacements({1.f}, h.skin.points, anchor, force);
  const glm::vec3 corner = force[h.skin.landmark("mouth.corner_l")], mid = force[h.skin.landmark("lip.upper_mid")];
  EXPECT_LT(corner.x, -3.5f);                      // the left corner (+x) moves medially ...
  EXPECT_LT(std::fabs(corner.y), 0.5f * std::fabs(corner.x));  // ... mostly sideways
  EXPECT_LT(glm::length(mid), 0.3f * glm::length(corner));
  const glm::vec3 cr = force[h.skin.landmark("mouth.corner_r")];
  EXPECT_NEAR(cr.x, -corner.x, 1e-3f);             // symmetric
}

}  // namespace
}  // namespace mien::anim
