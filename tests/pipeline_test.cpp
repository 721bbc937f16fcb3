// The stages together, without the renderer: the rule engine's tracks for the default utterance
// ("Julia prefers popcorn") drive the face rig, and the face does what the rules said — the lips
// close on the p's of "prefers" and "popcorn", the brows rise on the accents, the blink at the
// final pause closes the lids.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cstdio>
#include <map>

#include "anim/animate.h"
#include "anim/expressions.h"
#include "anim/face_rig.h"
#include "anim/muscles.h"
#include "scenes/head_generator.h"

namespace {

struct DrivenFace {
  mien::anim::Animation animation;
  mien::surface::HeadModel head;
  std::vector<std::vector<glm::vec3>> skin;  // head-space skin per frame (index = frame - 1)

  DrivenFace() : DrivenFace(mien::anim::load_utterance(mien::anim::default_utterance_path())) {}
  explicit DrivenFace(const mien::anim::Utterance& utt, double fps = 25) {
    mien::anim::AnimateOptions o;
    o.fps = fps;
    animation = mien::anim::animate(utt, o);
    head = mien::scenes::generate_head({});
    mien::anim::FaceRig rig(head, mien::anim::load_muscle_system(head));
    const auto& frames = animation.tracks.frames;
    for (size_t i = 0; i < frames.size(); ++i) {
      rig.solve(frames[i], static_cast<int>(i) + 1, i / animation.tracks.fps);
      skin.push_back(rig.head_space_skin());
    }
  }
  // The frame nearest a time of the utterance.
  const std::vector<glm::vec3>& at(double t) const {
    return skin.at(static_cast<size_t>(std::lround(t * animation.tracks.fps)));
  }
  float gap(const std::vector<glm::vec3>& p, const char* a, const char* b) const {
    return glm::distance(p[head.skin.landmark(a)], p[head.skin.landmark(b)]);
  }
  // Frames whose time lies in [t0, t1].
  std::vector<size_t> frames_in(double t0, double t1) const {
    std::vector<size_t> out;
    for (size_t i = 0; i < skin.size(); ++i)
      if (i / animation.tracks.fps >= t0 - 1e-9 && i / animation.tracks.fps <= t1 + 1e-9) out.push_back(i);
    return out;
  }
  float aperture(size_t frame) const { return gap(skin[frame], "lip.upper_mid", "lip.lower_mid"); }
  float width(size_t frame) const { return gap(skin[frame], "mouth.corner_l", "mouth.corner_r"); }
  float rise(const std::vector<glm::vec3>& p, const char* lm) const {
    const int v = head.skin.landmark(lm);
    return p[v].y - head.skin.points[v].y;
  }
};

const DrivenFace& driven_face() {
  static const DrivenFace r;
  return r;
}

TEST(Pipeline, LipsCloseOnTheBilabialsAndOpenOnTheVowels) {
  const DrivenFace& r = driven_face();
  const float open_aa = r.gap(r.at(1.254), "lip.upper_mid", "lip.lower_mid");  // 'aa of POPcorn
  const float open_ao = r.gap(r.at(1.56), "lip.upper_mid", "lip.lower_mid");   // ao of popCORN
  for (double t : {0.66, 1.15}) {  // p of "prefers", first p of "popcorn"
    const float closed = r.gap(r.at(t), "lip.upper_mid", "lip.lower_mid");
    EXPECT_LT(closed, 0.35f * open_aa) << "t=" << t << " closed " << closed << " open " << open_aa;
    EXPECT_LT(closed, 1.5f) << "t=" << t;
  }
  EXPECT_GT(open_aa, 3.f);
  EXPECT_GT(open_ao, 3.f);
}

TEST(Pipeline, BrowsRiseOnTheAccents) {
  const DrivenFace& r = driven_face();
  for (const char* lm : {"brow_l.inner", "brow_r.inner", "brow_l.outer", "brow_r.outer"}) {
    EXPECT_GT(r.rise(r.at(0.40), lm), 1.0f) << lm << " on L+H* (JULia)";
    EXPECT_GT(r.rise(r.at(1.30), lm), 1.0f) << lm << " on H* (POPcorn)";
  }
  // Symmetric rules, symmetric face.
  EXPECT_NEAR(r.rise(r.at(0.40), "brow_l.inner"), r.rise(r.at(0.40), "brow_r.inner"), 0.05f);
}

TEST(Pipeline, TheBlinkAtTheFinalPauseClosesTheLids) {
  const DrivenFace& r = driven_face();
  const auto& rest = r.head.skin.points;
  for (const char* side : {"eye_l", "eye_r"}) {
    const std::string up = std::string(side) + ".upper_lid", lo = std::string(side) + ".lower_lid";
    const float open = r.gap(rest, up.c_str(), lo.c_str());
    const float during = r.gap(r.at(1.92), up.c_str(), lo.c_str());  // closed 1.905-1.947
    const float before = r.gap(r.at(1.60), up.c_str(), lo.c_str());
    EXPECT_LT(during, 0.2f * open) << side << ": " << during << " of " << open;
    EXPECT_GT(before, 0.6f * open) << side;
  }
}

// ---------------------------------------------------------------- speech under every emotion
// "PApa, MA BA, WHO?": bilabials (p, m, b) before open vowels, accented and unaccented, and a
// rounded vowel; 0.1 s closures as in running speech.
const char* const kLipsUtt = R"(seed 4
( pa 0.20 0.50
  pa 0.50 0.80 H*
  ma 0.80 1.10
  ba 1.10 1.40 H*
  who 1.40 1.80 ) L-L%
pause period 1.80 2.30
phonemes
_ 0.00 0.20
p 0.20 0.30
aa 0.30 0.50
p 0.50 0.60
'aa 0.60 0.80
m 0.80 0.90
aa 0.90 1.10
b 1.10 1.20
'aa 1.20 1.40
w 1.40 1.50
'uw 1.50 1.80
_ 1.80 2.30
)";

struct LipFigures {
  float closure_max = 0;    // the widest of the bilabials' narrowest apertures, mm
  float open_median = 0;    // median of the open vowels' widest apertures, mm
  float open_accented = 0, open_plain = 0;  // mean widest aperture, accented / unaccented aa
  float rounded_width = 0;  // mouth width at the rounded vowel's narrowest, mm
  float rest_width = 0;     // mouth width at rest
  int most_flipped = 0;     // the most skin faces turned over in one frame (anim::plausibility)
};

LipFigures lip_figures(const std::string& emotion_line) {
  const DrivenFace f(mien::anim::parse_utterance(emotion_line + "\n" + kLipsUtt, "lips.utt"));
  LipFigures r;
  for (const auto& [t0, t1] : std::vector<std::pair<double, double>>{{0.2, 0.3}, {0.5, 0.6}, {0.8, 0.9}, {1.1, 1.2}}) {
    float narrowest = 1e9f;
    for (size_t i : f.frames_in(t0, t1)) narrowest = std::min(narrowest, f.aperture(i));
    r.closure_max = std::max(r.closure_max, narrowest);
  }
  std::vector<float> open;
  float acc = 0, plain = 0;
  for (const auto& [t0, t1] : std::vector<std::pair<double, double>>{{0.3, 0.5}, {0.6, 0.8}, {0.9, 1.1}, {1.2, 1.4}}) {
    float widest = 0;
    for (size_t i : f.frames_in(t0, t1)) widest = std::max(widest, f.aperture(i));
    open.push_back(widest);
    (t0 == 0.6 || t0 == 1.2 ? acc : plain) += widest / 2;
  }
  std::sort(open.begin(), open.end());
  r.open_median = 0.5f * (open[1] + open[2]);
  r.open_accented = acc;
  r.open_plain = plain;
  r.rounded_width = 1e9f;
  for (size_t i : f.frames_in(1.55, 1.8)) r.rounded_width = std::min(r.rounded_width, f.width(i));
  r.rest_width = f.gap(f.head.skin.points, "mouth.corner_l", "mouth.corner_r");
  for (const auto& skin : f.skin)
    r.most_flipped = std::max(r.most_flipped, mien::anim::plausibility(f.head, skin, {}).flipped_faces);
  return r;
}

const std::map<std::string, LipFigures>& lip_figures_by_emotion() {
  static const std::map<std::string, LipFigures> m = [] {
    std::map<std::string, LipFigures> out;
    for (const char* e : {"neutral", "anger", "disgust", "fear", "happiness", "sadness", "surprise"})
      out[e] = lip_figures(std::string("emotion ") + e + (std::string(e) == "neutral" ? "" : " 1.0"));
    for (const auto& [e, r] : out)
      std::printf("lips %-9s bilabial max %.2f mm, open vowels median %.2f mm (accented %.2f, plain %.2f), "
                  "rounded width %.2f of %.2f mm at rest, at most %d faces turned over\n",
                  e.c_str(), r.closure_max, r.open_median, r.open_accented, r.open_plain, r.rounded_width,
                  r.rest_width, r.most_flipped);
    return out;
  }();
  return m;
}

// No skin turns over while the face speaks and blinks under any emotion: the held poses of
// anim/expressions_test do not show what the springs do in motion. Disgust's cheek raise at full
// with the upper lids lowered turned the skin under the inner canthi over in six faces as the
// expression came on, while its held pose turned none; before the closing lids met at the height of
// the canthi beside them (anim/muscles.cpp, up_down_at_corner), every blink turned two faces over at
// the inner canthi under every emotion but sadness.
TEST(Pipeline, NoEmotionTurnsSkinOverInMotion) {
  for (const auto& [e, r] : lip_figures_by_emotion()) EXPECT_EQ(r.most_flipped, 0) << e;
}

TEST(Pipeline, BilabialsCloseUnderEveryEmotion) {
  for (const auto& [e, r] : lip_figures_by_emotion()) EXPECT_LT(r.closure_max, 1.5f) << e;
}

TEST(Pipeline, OpenVowelsStayOpenUnderEveryEmotion) {
  // No emotion seals the lips over an opening jaw (anger measured 2.75 mm against 9.8 neutral
  // before its lip AUs yielded to the open vowels, 8.4 against 12.1 with its lips pressed; 17.7
  // with its open-mouth prototype, neutral's 12.1 now the smallest of the seven).
  const float neutral = lip_figures_by_emotion().at("neutral").open_median;
  EXPECT_GT(neutral, 6.f);
  for (const auto& [e, r] : lip_figures_by_emotion()) {
    EXPECT_GT(r.open_median, 0.6f * neutral) << e;
    EXPECT_GT(r.open_median, 6.f) << e;
  }
}

// Rounded vowels narrow the mouth under every emotion, even over the smile: the rules yield the
// widening AUs (12, 20) to AU18, and AU18's incisivii labii draw the corners in as one shortening
// ring (muscles.tsv; ~1.6 mm on 'uw' in neutral before, and none under some emotions).
TEST(Pipeline, RoundedVowelsNarrowTheMouth) {
  for (const auto& [e, r] : lip_figures_by_emotion()) EXPECT_LT(r.rounded_width, r.rest_width - 3.f) << e;
  EXPECT_LT(lip_figures_by_emotion().at("neutral").rounded_width, lip_figures_by_emotion().at("neutral").rest_width - 5.f);
}

TEST(Pipeline, AccentedSyllablesOpenWider) {
  for (const auto& [e, r] : lip_figures_by_emotion()) EXPECT_GT(r.open_accented, r.open_plain + 0.5f) << e;
}

// Fear's blinks close the lids like neutral ones: AU5 yields to AU45 in the tracks, and in the rig
// the closing orbicularis oculi sets the upper lid's shell to closed over AU5 and the raised brows
// (closes=yes shell=2 in muscles.tsv; 2.4-2.5 mm of 11.7 before the shell).
TEST(Pipeline, BlinksCloseTheLidsUnderFear) {
  // Fear raises the upper lids (AU5 0.6): its blinks must still close them. At 100 fps, so that
  // frames fall in the 1/24 s closed phase.
  const DrivenFace f(mien::anim::parse_utterance(std::string("emotion fear 1.0\n") + kLipsUtt, "fear.utt"), 100);
  const auto& rest = f.head.skin.points;
  int closed_blinks = 0;
  for (const auto& a : f.animation.actions) {
    if (!a.aus.count(45)) continue;
    for (const char* side : {"eye_l", "eye_r"}) {
      const std::string up = std::string(side) + ".upper_lid", lo = std::string(side) + ".lower_lid";
      const float open = f.gap(rest, up.c_str(), lo.c_str());
      float narrowest = 1e9f;
      for (size_t i : f.frames_in(a.apex_start, a.apex_end + 0.04)) narrowest = std::min(narrowest, f.gap(f.skin[i], up.c_str(), lo.c_str()));
      std::printf("fear blink at %.2f s %s: %.2f mm of %.2f\n", a.start, side, narrowest, open);
      EXPECT_LT(narrowest, 0.1f * open) << side << " blink at " << a.start << ": " << narrowest << " mm of " << open;
    }
    ++closed_blinks;
  }
  EXPECT_GE(closed_blinks, 1);
}

}  // namespace
