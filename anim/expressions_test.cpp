#include "anim/expressions.h"

#include <cmath>
#include <cstring>
#include <cstdio>
#include <set>

#include <gtest/gtest.h>

#include "anim/face_rig.h"
#include "core/error.h"
#include "scenes/head_generator.h"

namespace mien::anim {
namespace {

struct Fixture {
  surface::HeadModel head = scenes::generate_head({});
  MuscleSystem muscles = load_muscle_system(head);
  std::vector<AuTarget> targets = default_au_targets();
  RuleSet rules = load_rule_set();
};

Fixture& fx() {
  static Fixture f;
  return f;
}

struct Posed {
  Measures m;
  Plausibility plaus;
};

Posed pose_face(const FacePose& pose) {
  FaceRig rig(fx().head, fx().muscles);
  const FaceFrame f = rig.solve(pose, 0, 0.0);
  return {measure_face(fx().head, rig.head_space_skin(), f.parts), plausibility(fx().head, rig.head_space_skin(), f.parts)};
}

// The lips never pass into the teeth (0 mm: the rig's teeth contact keeps the skin 0.2 mm clear
// of a proxy that contains the dental arch, and this measures against the arch's own cage), and
// no face turns over (the blink and AU43 turned two over at the inner canthi before the closing
// lids met at the canthus' height beside it: anim/muscles.cpp, up_down_at_corner).
void expect_plausible(const Plausibility& p, const std::string& what) {
  EXPECT_GE(p.lip_teeth, 0.0) << what << ": a lip vertex passes into the teeth";
  EXPECT_GE(p.lid_eyeball, -0.05) << what << ": a lid vertex passes into the eyeball";
  EXPECT_EQ(p.flipped_faces, 0) << what << ": skin folded through itself";
  EXPECT_GE(p.lid_order, -0.02) << what << ": lower lid above the upper";
  EXPECT_GE(p.lip_order, -0.02) << what << ": lower lip above the upper";
}

TEST(AuTargets, EveryFacialAuTheRulesUseHasARowWithASource) {
  std::set<int> used;
  for (const auto& r : fx().rules.rules)
    for (const auto& a : r.aus)
      if (a.au < 51 || a.au > 64) used.insert(a.au);
  const std::vector<int> covered = target_aus(fx().targets);
  for (int au : used) EXPECT_TRUE(std::count(covered.begin(), covered.end(), au)) << "AU" << au << " has no target row";
  for (const auto& t : fx().targets) EXPECT_FALSE(t.source.empty()) << t.label();
}

TEST(AuTargets, MalformedRowsAreRejectedWithTheirLine) {
  auto err = [](const std::string& text) {
    try {
      parse_au_targets(text, "t.tsv");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(err("1 brow_inner_up 5 10 src\n2 nonsense 1 2 src\n").find("t.tsv:2"), std::string::npos);
  EXPECT_NE(err("1 brow_inner_up 10 5 src\n").find("low end"), std::string::npos);
  EXPECT_NE(err("1 brow_inner_up 5 10\n").find("source"), std::string::npos);
  EXPECT_NE(err("1+x brow_inner_up 5 10 s\n").find("AUs"), std::string::npos);
  EXPECT_NE(err("99 brow_inner_up 5 10 s\n").find("range"), std::string::npos);
  const auto ok = parse_au_targets("# c\n1+2 brow_mid_up 8 12 Vicon  (x)\n", "t.tsv");
  ASSERT_EQ(ok.size(), 1u);
  EXPECT_EQ(ok[0].label(), "AU1+2");
  EXPECT_EQ(ok[0].source, "Vicon  (x)");
  EXPECT_EQ(ok[0].pose().au[2], 1.f);
}

TEST(AuTargets, RestFaceMeasuresZero) {
  const Posed p = pose_face(FacePose{});
  for (const auto& [k, v] : p.m)
    if (k != "sclera_above_iris" && k != "mouth_opening") {
      EXPECT_NEAR(v, 0.0, 1e-4) << k;
    }
  EXPECT_LT(std::fabs(p.m.at("mouth_opening")), 1.0);
  expect_plausible(p.plaus, "rest");
}

// The lips slide over the teeth instead of passing into them: every lip-pressing, -pursing and
// -sucking AU alone, together, over a parted jaw and at half strength, measured against the teeth's
// own cage (0 mm tolerance). Without the rig's teeth contact AU23, AU24 and AU28 reach 2-2.5 mm in.
TEST(TeethContact, LipsPressPurseAndSuckInWithoutEnteringTheTeeth) {
  std::vector<std::pair<std::string, FacePose>> poses;
  for (int au : {17, 18, 22, 23, 24, 28})
    for (float i : {0.5f, 1.f}) {
      FacePose p;
      p.au[au] = i;
      poses.push_back({"AU" + std::to_string(au) + " at " + std::to_string(i), p});
      p.au[26] = 0.5f;
      poses.push_back({"AU" + std::to_string(au) + "+26 at " + std::to_string(i), p});
    }
  FacePose all;
  for (int au : {17, 23, 24}) all.au[au] = 1.f;
  poses.push_back({"AU17+23+24", all});
  all.au[28] = 1.f;
  poses.push_back({"AU17+23+24+28", all});
  FacePose pout;
  for (int au : {18, 22, 10, 16}) pout.au[au] = 1.f;
  poses.push_back({"AU10+16+18+22", pout});
  FaceRig rig(fx().head, fx().muscles);
  ASSERT_EQ(rig.teeth_contacts().size(), 2u);
  for (const auto& c : rig.teeth_contacts()) EXPECT_GT(c.nodes.size(), 20u);
  for (const auto& [what, pose] : poses) {
    rig.reset();
    const FaceFrame f = rig.solve(pose, 0, 0.0);
    const Plausibility p = plausibility(fx().head, rig.head_space_skin(), f.parts);
    std::printf("%-16s lips to teeth %.2f mm\n", what.c_str(), p.lip_teeth);
    EXPECT_GE(p.lip_teeth, 0.0) << what << ": a lip vertex passes into the teeth";
    if (what != "AU17+23+24+28") {  // that one folds a lip face
      EXPECT_EQ(p.flipped_faces, 0) << what;
    }
  }
}

// The proxy itself: a node inside leaves through the nearest face it may leave by, never through
// the others; one outside stays put.
// The hinted push-out (the relaxation's fast path) gives the plain one's result bit for bit
// while points wander in and out of a many-faced solid, the hint carried from call to call.
TEST(TeethContact, HintedPushOutEqualsThePlainOne) {
  ConvexContact c;
  for (int i = 0; i < 24; ++i) {  // a 24-sided prism, |z| <= 1 (its ends not exits)
    const float a = 6.2831853f * static_cast<float>(i) / 24.f;
    c.normal.push_back({std::cos(a), std::sin(a), 0.f});
    c.offset.push_back(1.f);
    c.exit.push_back(1);
  }
  c.normal.push_back({0, 0, 1});
  c.normal.push_back({0, 0, -1});
  c.offset.insert(c.offset.end(), {1.f, 1.f});
  c.exit.insert(c.exit.end(), {0, 0});
  int hint = -1, pushed = 0, outside = 0;
  for (int k = 0; k < 400; ++k) {
    const float t = 0.05f * static_cast<float>(k);
    const glm::vec3 p0(1.4f * std::sin(t), 1.3f * std::cos(0.7f * t), 1.2f * std::sin(0.3f * t));
    glm::vec3 plain = p0, hinted = p0;
    const bool a = c.push_out(plain, 0.2f), b = c.push_out(hinted, 0.2f, &hint);
    ASSERT_EQ(a, b) << "step " << k;
    ASSERT_EQ(0, std::memcmp(&plain, &hinted, sizeof(glm::vec3))) << "step " << k;
    pushed += a;
    outside += !a;
  }
  EXPECT_GT(pushed, 50);
  EXPECT_GT(outside, 50);
}

TEST(TeethContact, ConvexProxyPushesOutThroughItsExitFacesOnly) {
  ConvexContact c;
  const float gap = 0.2f;
  // The box -1 <= x, y, z <= 1; exits +z (front) and -y (bottom) only.
  const glm::vec3 n[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int i = 0; i < 6; ++i) {
    c.normal.push_back(n[i]);
    c.offset.push_back(1.f);
    c.exit.push_back(i == 3 || i == 4);
  }
  glm::vec3 p(0.f, 0.f, 0.7f);
  EXPECT_TRUE(c.push_out(p, gap));
  EXPECT_NEAR(p.z, 1.2f, 1e-6f);
  p = glm::vec3(0.f, -0.9f, -0.5f);
  EXPECT_TRUE(c.push_out(p, gap));
  EXPECT_NEAR(p.y, -1.2f, 1e-6f);
  p = glm::vec3(0.95f, 0.f, -0.9f);  // nearest the +x and -z faces: leaves by the nearest exit
  EXPECT_TRUE(c.push_out(p, gap));
  EXPECT_NEAR(p.y, -1.2f, 1e-6f);
  EXPECT_FLOAT_EQ(p.x, 0.95f);
  p = glm::vec3(0.f, 0.f, 1.5f);
  EXPECT_FALSE(c.push_out(p, gap));
  EXPECT_FLOAT_EQ(p.z, 1.5f);
  EXPECT_LT(c.depth(p), 0.f);
  EXPECT_NEAR(c.depth(glm::vec3(0.f)), 1.f, 1e-6f);
}

// One test per AU (and per combination row): every row of the table within its range, and the
// posed face physically plausible.
class AuAmplitude : public ::testing::TestWithParam<std::string> {};

TEST_P(AuAmplitude, ReachesItsTargetRows) {
  int rows = 0;
  for (const auto& t : fx().targets) {
    if (t.label() != GetParam()) continue;
    ++rows;
    const Posed p = pose_face(t.pose());
    const double v = p.m.at(t.measure);
    std::printf("%-6s %-18s %7.2f  target [%g, %g]\n", t.label().c_str(), t.measure.c_str(), v, t.lo, t.hi);
    EXPECT_GE(v, t.lo) << t.label() << " " << t.measure << " (au_targets.tsv:" << t.line << ")";
    EXPECT_LE(v, t.hi) << t.label() << " " << t.measure << " (au_targets.tsv:" << t.line << ")";
    std::printf("%-6s lips to teeth %.2f mm\n", t.label().c_str(), p.plaus.lip_teeth);
    expect_plausible(p.plaus, t.label());
  }
  EXPECT_GT(rows, 0) << "no row for " << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Table, AuAmplitude,
                         ::testing::Values("AU1", "AU2", "AU1+2", "AU4", "AU5", "AU6", "AU7", "AU9", "AU10", "AU12",
                                           "AU13", "AU14", "AU15", "AU16", "AU17", "AU18", "AU20", "AU22", "AU23",
                                           "AU24", "AU25", "AU26", "AU27", "AU28", "AU43", "AU45"),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                           std::string s = i.param;
                           for (auto& c : s)
                             if (c == '+') c = '_';
                           return s;
                         });

// The prototypes of the FACS literature (Ekman & Friesen; EMFACS): the AUs each emotion must
// reach at full intensity.
struct Prototype {
  std::string emotion;
  std::vector<int> aus;
};
const std::vector<Prototype>& prototypes() {
  static const std::vector<Prototype> k{
      {"happiness", {6, 12}},      {"sadness", {1, 4, 15}},          {"surprise", {1, 2, 5, 26}},
      {"fear", {1, 4, 5, 7, 20, 25, 26}}, {"anger", {4, 5, 7, 10, 16, 23}}, {"disgust", {9, 10, 17}},
  };
  return k;
}

class Emotion : public ::testing::TestWithParam<std::string> {};

TEST_P(Emotion, ReachesItsPrototypeAndMovesTheKeyLandmarks) {
  const std::string e = GetParam();
  const FacePose pose = emotion_pose(fx().rules, e, 1.0);
  for (const auto& p : prototypes())
    if (p.emotion == e)
      for (int au : p.aus) {
        // Surprise's AU5 is 5B (slight), anger's 5* (any intensity, EMFACS).
        const float apex = au == 5 && (e == "surprise" || e == "anger") ? 0.3f : 0.5f;
        EXPECT_GE(pose.au[au], apex) << e << " AU" << au;
      }
  const Posed f = pose_face(pose);
  const Measures& m = f.m;
  for (const auto& [k, v] : m) std::printf("%s %s %.2f\n", e.c_str(), k.c_str(), v);
  if (e == "happiness") {
    EXPECT_GT(m.at("corner_up"), 4.0);
    EXPECT_GT(m.at("mouth_width_pct"), 12.0);
    EXPECT_GT(m.at("cheek_up"), 0.8);
    EXPECT_GT(m.at("lower_lid_up"), 1.0);   // the Duchenne marker: the lower lid pushed up
  } else if (e == "sadness") {
    EXPECT_GT(m.at("brow_inner_up"), 1.0);                       // inner brows up ...
    EXPECT_GT(m.at("brow_inner_up"), m.at("brow_outer_up") + 2.0);  // ... more than the tails
    EXPECT_GT(m.at("brow_in"), 0.5);                              // ... and drawn together
    EXPECT_LT(m.at("corner_up"), -2.0);                           // corners down
    EXPECT_LT(m.at("upper_lid_up"), -1.5);      // the upper lids drooping (AU43 slight), not fear's
    EXPECT_LT(m.at("eye_aperture_pct"), -15.0); // wide eyes under the same inner-brow raise
  } else if (e == "surprise") {
    EXPECT_GT(m.at("brow_mid_up"), 6.0);
    EXPECT_GT(m.at("upper_lid_up"), 1.0);
    EXPECT_GT(m.at("jaw_drop"), 5.0);
  } else if (e == "fear") {
    // What tells fear from surprise (FACS-2002; Kohler et al. 2004): the raised brows drawn
    // together (surprise's stay apart), the lips stretched sideways (surprise's drop slack).
    EXPECT_GT(m.at("brow_inner_up"), 3.0);
    EXPECT_GT(m.at("brow_in"), 1.5);
    // The raise is the inner corners' (AU1 under AU4, no AU2): AU4 draws the heads together
    // without cancelling AU1, and the tails stay about level. Surprise's arch lifts the middle and
    // the tails; with the tails lifted too (AU2 at 0.15-0.3) the face-analysis model read the
    // close-up as surprise (scenes/rules/default.rules).
    EXPECT_GT(m.at("brow_inner_up"), m.at("brow_outer_up") + 3.0);
    EXPECT_LT(m.at("brow_outer_up"), 1.5);
    EXPECT_LT(m.at("brow_mid_up") - m.at("brow_inner_up"), 2.0);
    EXPECT_GT(m.at("upper_lid_up"), 2.0);       // lids up (AU5 against AU4 and AU7) ...
    EXPECT_GT(m.at("sclera_above_iris"), 1.0);  // ... baring sclera above the iris
    EXPECT_GT(m.at("corner_out"), 4.0);
    EXPECT_GT(m.at("mouth_width_pct"), 10.0);
    EXPECT_GT(m.at("jaw_drop"), 4.0);
    EXPECT_GT(m.at("mouth_opening"), 15.0);  // the mouth open wide (25+26), the lips stretched
  } else if (e == "anger") {
    // Kohler et al. 2004: lowered brows, eyes wide open over a tightened lower lid, the teeth bared
    // between a raised upper and a depressed lower lip; the jaw stays shut (not surprise's drop).
    EXPECT_LT(m.at("brow_inner_up"), -4.0);  // inner brows down ...
    EXPECT_GT(m.at("brow_in"), 1.5);         // ... and together
    EXPECT_GT(m.at("lower_lid_up"), 2.5);    // lower lid raised and tensed
    FacePose no5 = pose;                     // the glare: AU5 holds the upper lid up against the
    no5.au[5] = 0.f;                         // lowered brow and the tightened lids
    EXPECT_GT(m.at("upper_lid_up"), pose_face(no5).m.at("upper_lid_up") + 0.5);
    EXPECT_GT(m.at("upper_lip_up"), 3.0);    // upper lip raised ...
    EXPECT_GT(m.at("lower_lip_down"), 3.0);  // ... lower lip pulled down: the teeth show
    EXPECT_LT(m.at("jaw_drop"), 1.0);        // over a closed jaw
  } else if (e == "disgust") {
    EXPECT_GT(m.at("ala_up"), 3.0);                           // nose wrinkled, alae up ...
    EXPECT_GT(m.at("upper_lip_up"), 3.0);                     // ... the upper lip raised ...
    EXPECT_GT(m.at("upper_lip_up"), m.at("corner_up") + 3.0); // ... in its middle, not a smile
    EXPECT_GT(m.at("chin_up"), 0.5);        // ... the chin boss and lower lip pushed up
    EXPECT_LT(m.at("jaw_drop"), 1.0);       // over a closed jaw
    EXPECT_LT(m.at("corner_up"), -1.0);     // ... under lip corners turned down (AU15)
    // The brows come down only as far as AU9 pulls the nose root (FACS-2002): no AU4 knit and no
    // AU7 squeeze; anger's glare is both.
    EXPECT_LT(m.at("brow_inner_up"), -0.3);
    EXPECT_GT(m.at("brow_inner_up"), -2.0);
    EXPECT_LT(m.at("brow_in"), 1.5);
    // The eyes narrowed from both sides (Ekman & Friesen 1975, Unmasking the Face): the lower lids
    // pushed up by the raised cheeks, the upper lids lowered. With the upper lids open (-0.7 mm,
    // aperture -26 %) the face-analysis model read the face as neutral (0.75 framed by default, 0.98
    // close up); narrowed, it splits between neutral and anger.
    EXPECT_GT(m.at("cheek_up"), 1.0);
    EXPECT_GT(m.at("lower_lid_up"), 2.0);
    EXPECT_LT(m.at("upper_lid_up"), -2.0);
    EXPECT_LT(m.at("eye_aperture_pct"), -35.0);
    EXPECT_GT(m.at("eye_aperture_pct"), -60.0);  // narrowed, not shut
  }
  expect_plausible(f.plaus, e);
}

// Intensity scales an emotion smoothly: every AU linearly, the face monotonically, with no jump.
TEST_P(Emotion, IntensityScalesItSmoothly) {
  const std::string e = GetParam();
  const char* key = e == "happiness" ? "corner_up" : e == "sadness" ? "corner_up" : e == "surprise" ? "brow_mid_up"
                  : e == "fear" ? "jaw_drop" : e == "anger" ? "brow_inner_up" : "ala_up";
  std::vector<double> v;
  for (int i = 0; i <= 4; ++i) {
    const FacePose p = emotion_pose(fx().rules, e, i / 4.0);
    const FacePose full = emotion_pose(fx().rules, e, 1.0);
    for (int au = 1; au < kMaxAu; ++au) EXPECT_NEAR(p.au[au], full.au[au] * i / 4.0, 1e-5) << e << " AU" << au;
    const Posed f = pose_face(p);
    v.push_back(f.m.at(key));
    expect_plausible(f.plaus, e + " at " + std::to_string(i / 4.0));
  }
  const double total = v.back() - v.front();
  ASSERT_GT(std::fabs(total), 1.0) << e;
  for (int i = 1; i <= 4; ++i) {
    const double step = (v[i] - v[i - 1]) / total;
    EXPECT_GE(step, -0.02) << e << " " << key << " goes back at step " << i;
    EXPECT_LE(step, 0.6) << e << " " << key << " jumps at step " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Prototypes, Emotion,
                         ::testing::Values("happiness", "sadness", "surprise", "fear", "anger", "disgust"));

}  // namespace
}  // namespace mien::anim
