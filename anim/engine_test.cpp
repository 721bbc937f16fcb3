// Behaviour of the rule engine, channel by channel, on small utterances written here.
#include "anim/engine.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

#include "anim/animation_io.h"
#include "anim/test_util.h"
#include "anim/track_builder.h"
#include "core/error.h"
#include "core/files.h"

namespace mien::anim {
namespace {

using testing::blinks;
using testing::by_channel;
using testing::by_rule;
using testing::run;
using testing::kGapUtt;

// `n` words "pa" (p 0.1 s + aa 0.2 s) in one phrase, no accents, no pauses: no voluntary blinks.
std::string pa_utterance(int n, const std::string& head = "emotion neutral") {
  std::ostringstream s;
  s << head << "\n( ";
  for (int i = 0; i < n; ++i) s << "pa " << 0.3 * i << " " << 0.3 * (i + 1) << "\n";
  s << ") L-L%\nphonemes\n";
  for (int i = 0; i < n; ++i) s << "p " << 0.3 * i << " " << 0.3 * i + 0.1 << "\naa " << 0.3 * i + 0.1 << " " << 0.3 * (i + 1) << "\n";
  return s.str();
}

std::string ten_seconds(const std::string& emotion_line) {
  std::string t = read_text_file(data_file("utterances/ten_seconds.utt"));
  const auto p = t.find("emotion neutral");
  return t.replace(p, 15, emotion_line);
}


// --------------------------------------------------------------------------- blinks
TEST(Blinks, PhasesAreAnEighthATwentyFourthAndATwelfthInSilence) {
  const Animation a = run(R"(( one 0.0 0.3 ) L-
pause comma 0.3 1.5
( two 1.5 1.8 ) L-L%
phonemes
w 0.0 0.1
'ah 0.1 0.2
n 0.2 0.3
_ 0.3 1.5
t 1.5 1.6
'uw 1.6 1.8
)");
  const auto b = by_rule(a, "blink_on_pause");
  ASSERT_EQ(b.size(), 1u);
  EXPECT_DOUBLE_EQ(b[0]->start, 0.3);  // in synchrony with the pause
  EXPECT_NEAR(b[0]->apex_start - b[0]->start, 1.0 / 8, 1e-5);
  EXPECT_NEAR(b[0]->apex_end - b[0]->apex_start, 1.0 / 24, 1e-5);
  EXPECT_NEAR(b[0]->end - b[0]->apex_end, 1.0 / 12, 1e-5);
  EXPECT_NEAR(b[0]->end - b[0]->start, 0.25, 1e-5);
  EXPECT_DOUBLE_EQ(b[0]->aus.at(45), 1.0);
}

TEST(Blinks, DuringSpeechPhasesSnapToPhonemeBoundaries) {
  AnimateOptions o;
  o.fps = 200;
  const Animation a = run(testing::julia("emotion neutral\nrate slow"), o);
  const auto b = by_rule(a, "blink_on_accent");
  ASSERT_EQ(b.size(), 2u);  // L+H* on Julia, H* on popcorn
  RuleContext c(a.utterance, a.rules, a.profile);
  auto on_boundary = [&](double t) {
    return std::any_of(c.boundaries.begin(), c.boundaries.end(), [&](double x) { return std::abs(x - t) < 1e-9; });
  };
  for (const Action* x : b) {
    // Starts on the stressed vowel; each phase within half its nominal length.
    EXPECT_TRUE(on_boundary(x->start));
    EXPECT_NEAR(x->apex_start - x->start, 1.0 / 8, 0.5 / 8);
    EXPECT_NEAR(x->apex_end - x->apex_start, 1.0 / 24, 0.5 / 24);
    EXPECT_NEAR(x->end - x->apex_end, 1.0 / 12, 0.5 / 12);
    EXPECT_NEAR(x->end - x->start, 0.25, 0.25 * 0.5);
    EXPECT_TRUE(on_boundary(x->apex_start) && on_boundary(x->apex_end) && on_boundary(x->end));
    // In the tracks: the eyes are shut in the closed phase and open before and after.
    const int closed = static_cast<int>(std::ceil((x->apex_start + 1e-6) * o.fps));
    EXPECT_NEAR(a.tracks.frames[closed].au[45], 1.0, 1e-6);
    EXPECT_NEAR(a.tracks.frames[static_cast<int>(std::floor(x->start * o.fps)) - 1].au[45], 0.0, 1e-6);
    EXPECT_NEAR(a.tracks.frames[static_cast<int>(std::ceil(x->end * o.fps)) + 1].au[45], 0.0, 1e-6);
  }
  EXPECT_DOUBLE_EQ(b[0]->start, a.utterance.phonemes[a.utterance.words[0].stressed].start);
}

TEST(Blinks, PeriodicBlinkOnEveryGapLongerThanThePeriod) {
  const Animation a = run(pa_utterance(40));  // 12 s, no voluntary blinks
  const double period = a.profile.blink_period;
  ASSERT_DOUBLE_EQ(period, 4.8);
  const auto b = blinks(a);
  ASSERT_EQ(b.size(), 2u);
  double last = -a.rules.setting("blink.before_start") * period;  // the last blink before the utterance
  for (const Action* x : b) {
    EXPECT_EQ(x->channel, Channel::Manipulator);
    EXPECT_EQ(x->trigger.kind, "period");
    EXPECT_LE(x->start - last, period + 1e-9);
    EXPECT_GT(x->start - last, period - 0.3);  // the segment closest to the period
    // It starts on a phonemic segment.
    EXPECT_TRUE(std::any_of(a.utterance.phonemes.begin(), a.utterance.phonemes.end(),
                            [&](const Phoneme& p) { return std::abs(p.start - x->start) < 1e-9; }));
    EXPECT_NEAR(x->end - x->start, 0.25, 0.125);
    last = x->start;
  }
  EXPECT_LE(a.utterance.duration - last, period);
}

TEST(Blinks, PeriodicBlinksFillOnlyTheGapsVoluntaryBlinksLeave) {
  const std::string utt = ten_seconds("emotion neutral");
  const char* profile = "blink_period 2.0\n";
  const Animation a = run(utt, {}, "", profile);
  const auto b = blinks(a);
  int periodic = 0;
  double last = 0;
  for (const Action* x : b) {
    EXPECT_LE(x->start - last, 2.0 + 1e-9) << "gap ending at " << x->start;
    periodic += x->channel == Channel::Manipulator;
    last = x->start;
  }
  EXPECT_GT(periodic, 0);
  EXPECT_LT(periodic, static_cast<int>(b.size()));  // voluntary blinks on the pauses remain
}

TEST(Blinks, PeriodicBlinkInsideALongSilenceComesAtThePeriod) {
  const Animation a = run(R"(( a 0.0 0.3 ) L-
( b 7.0 7.3 ) L-L%
phonemes
'aa 0.0 0.3
_ 0.3 7.0
b 7.0 7.1
'iy 7.1 7.3
)", {}, "delete blink_on_pause\n");
  const auto b = blinks(a);
  ASSERT_FALSE(b.empty());
  EXPECT_NEAR(b[0]->start, 4.8 * (1 - a.rules.setting("blink.before_start")), 1e-9);
}

// --------------------------------------------------------------------------- punctuators
TEST(Punctuators, StartAndEndWithTheirPause) {
  for (const std::string& utt : {testing::julia(), read_text_file(data_file("utterances/angry.utt")),
                                 read_text_file(data_file("utterances/question.utt")), ten_seconds("emotion neutral")}) {
    const Animation a = run(utt);
    const auto p = by_channel(a, Channel::Punctuator);
    ASSERT_FALSE(p.empty());
    for (const Action* x : p) {
      ASSERT_EQ(x->trigger.kind, "pause");
      const auto it = std::find_if(a.utterance.pauses.begin(), a.utterance.pauses.end(),
                                   [&](const Pause& q) { return q.start == x->trigger.start; });
      ASSERT_NE(it, a.utterance.pauses.end());
      EXPECT_DOUBLE_EQ(x->start, it->start) << x->rule;
      if (!x->aus.count(45)) {
        EXPECT_DOUBLE_EQ(x->end, it->end) << x->rule;  // blinks are 1/4 s
      }
    }
  }
}

TEST(Punctuators, TypeFollowsPauseAndEmotion) {
  const Animation angry = run(read_text_file(data_file("utterances/angry.utt")));
  ASSERT_EQ(by_rule(angry, "comma_frown_anger").size(), 1u);
  EXPECT_GT(by_rule(angry, "comma_frown_anger")[0]->aus.at(4), 0.3);
  ASSERT_EQ(by_rule(angry, "period_frown").size(), 1u);
  EXPECT_TRUE(by_rule(angry, "period_frown")[0]->aus.count(4));
  const Animation q = run(read_text_file(data_file("utterances/question.utt")));
  ASSERT_EQ(by_rule(q, "question_brow_raise").size(), 1u);
  EXPECT_TRUE(by_rule(q, "question_brow_raise")[0]->aus.count(1) && by_rule(q, "question_brow_raise")[0]->aus.count(2));
  EXPECT_TRUE(by_rule(q, "comma_frown_anger").empty());
  // Neutral commas are not frowned on; they get a slow head movement across the whole pause.
  const Animation n = run(ten_seconds("emotion neutral"));
  EXPECT_TRUE(by_rule(n, "comma_frown_anger").empty());
  const auto slow = by_rule(n, "comma_slow_head");
  ASSERT_EQ(slow.size(), 3u);
  for (const Action* x : slow) EXPECT_NEAR(x->apex_start - x->start, 0.5 * (x->end - x->start), 1e-9);
  // A final pause coincides with stillness: head and eyes are held.
  const auto still = by_rule(n, "final_stillness");
  ASSERT_EQ(still.size(), 2u);
  EXPECT_TRUE(still[0]->hold.count("head") && still[0]->hold.count("eyes"));
}

TEST(Punctuators, DisgustWrinklesTheNoseOnSilences) {
  const Animation a = run(ten_seconds("emotion disgust 0.7"));
  const auto d = by_rule(a, "disgust_nose_wrinkle_on_silence");
  ASSERT_EQ(d.size(), a.utterance.pauses.size());
  // 0.3..0.8 at intensity 0.7, then gated by disgust's movement factor 0.8 (at 0.7: 0.86).
  for (const Action* x : d) EXPECT_NEAR(x->aus.at(9), (0.3 + 0.5 * 0.7) * (1 + (0.8 - 1) * 0.7), 1e-9);
  EXPECT_TRUE(by_rule(run(ten_seconds("emotion happiness 0.7")), "disgust_nose_wrinkle_on_silence").empty());
}

// --------------------------------------------------------------------------- conversational
TEST(Conversational, SignalOnEveryAccentTheProfileMarks) {
  for (const char* profile : {"default", "reserved", "expressive"}) {
    const SpeakerProfile p = find_profile(profile);
    const Animation a =
        run(ten_seconds("emotion neutral"), {}, "", read_text_file(data_file(std::string("profiles/") + profile + ".profile")));
    int marked = 0;
    for (const Word& w : a.utterance.words) {
      if (!w.accent) continue;
      const bool has = std::any_of(a.actions.begin(), a.actions.end(), [&](const Action& x) {
        return x.channel == Channel::Conversational && x.trigger.kind == "accent" && x.trigger.start == w.start;
      });
      EXPECT_EQ(has, p.marks(*w.accent)) << profile << " " << w.text << " " << *w.accent;
      marked += p.marks(*w.accent);
    }
    EXPECT_GT(marked, 0);
  }
}

TEST(Conversational, BrowsByAccentTypeAndHeadNods) {
  const Animation a = run(ten_seconds("emotion neutral"));
  for (const Action* x : by_rule(a, "brow_raise_on_accent")) EXPECT_NE(x->trigger.label, "L*");
  const auto frown = by_rule(a, "frown_on_low_accent");
  ASSERT_EQ(frown.size(), 1u);
  EXPECT_EQ(frown[0]->trigger.word, "nobody");
  EXPECT_EQ(by_rule(a, "nod_on_accent").size(), 10u);  // every accent but L*+H/H+L*/H*+L
}

TEST(Conversational, WordLevelAtNormalRateSyllableLevelWhenSlow) {
  const Animation normal = run(testing::julia("emotion neutral\nrate normal"));
  const Animation slow = run(testing::julia("emotion neutral\nrate slow"));
  const Action* wn = by_rule(normal, "brow_raise_on_accent")[0];
  const Action* ws = by_rule(slow, "brow_raise_on_accent")[0];
  EXPECT_DOUBLE_EQ(wn->apex_start, 0.220);
  EXPECT_DOUBLE_EQ(wn->apex_end, 0.568);  // the word Julia
  EXPECT_DOUBLE_EQ(ws->apex_start, 0.220);
  EXPECT_DOUBLE_EQ(ws->apex_end, 0.483);  // its stressed syllable "jh uw l"
}

TEST(Conversational, OnsetAndOffsetBySynchrony) {
  // Phonemes every 0.05 s: the onset 0.15 and offset 0.25 land exactly on boundaries.
  std::ostringstream s;
  s << "rate normal\n( mama 0.5 1.0 H* ) L-L%\nphonemes\n_ 0.0 0.5\n";
  const char* ph[] = {"m", "'aa", "m", "aa"};
  for (int i = 0; i < 4; ++i) s << ph[i] << " " << 0.5 + 0.125 * i << " " << 0.5 + 0.125 * (i + 1) << "\n";
  s << "_ 1.0 1.5\n";
  const Animation a = run(s.str());
  const Action* x = by_rule(a, "brow_raise_on_accent")[0];
  // Before 0.5 the only boundary is 0.0 (too far from 0.35): the onset is the rule's 0.15 s.
  EXPECT_NEAR(x->start, 0.35, 1e-9);
  // After 1.0 the closest boundary to 1.25 is 1.5 (too far): the offset is 0.25 s exactly.
  EXPECT_NEAR(x->end, 1.25, 1e-9);
  // Inside speech the onset snaps: nod starts on the syllable (0.5) minus 0.08 -> no boundary;
  // the offset 0.14 after apex end (0.56) -> 0.70, the closest boundary is 0.75 (within 50%).
  const Action* nod = by_rule(a, "nod_on_accent")[0];
  EXPECT_NEAR(nod->end, 0.75, 1e-9);
}

TEST(Conversational, OnsetsCanSnapToWordsOrNothing) {
  const std::string utt = ten_seconds("emotion neutral");
  auto brow = [&](const char* snap) {
    const Animation a = run(utt, {}, std::string(R"(rule brow_raise_on_accent
  channel conversational
  level word
  on accent H*
  aus AU1 0.4
  timing span onset 0.3 offset 0.3 snap )") + snap + "\nend\n");
    std::vector<std::pair<double, double>> v;
    for (const Action* x : by_rule(a, "brow_raise_on_accent")) v.push_back({x->start, x->end});
    return std::make_pair(a.utterance, v);
  };
  const auto [u, words] = brow("word");
  // Each onset starts on a word boundary, or 0.3 s before its word when none is near enough.
  int snapped = 0;
  for (const auto& span : words) {
    const double s = span.first;  // a plain variable: clang before 16 cannot capture a structured binding
    const bool on_word = std::any_of(u.words.begin(), u.words.end(), [&](const Word& w) {
      return std::abs(w.start - s) < 1e-9 || std::abs(w.end - s) < 1e-9;
    });
    const bool unsnapped = std::any_of(u.words.begin(), u.words.end(),
                                       [&](const Word& w) { return std::abs(w.start - 0.3 - s) < 1e-9; });
    EXPECT_TRUE(on_word || unsnapped || s == 0.0) << s;
    snapped += on_word;
  }
  EXPECT_GT(snapped, 2);
  const auto none = brow("none").second;
  const Utterance& uu = u;
  size_t k = 0;
  for (const Word& w : uu.words)
    if (w.accent == std::string("H*")) {
      ASSERT_LT(k, none.size());
      EXPECT_NEAR(none[k].first, std::max(0.0, w.start - 0.3), 1e-9);
      EXPECT_NEAR(none[k].second, std::min(uu.duration, w.end + 0.3), 1e-9);
      ++k;
    }
  EXPECT_EQ(k, none.size());
}

// --------------------------------------------------------------------------- regulators
TEST(Regulators, HeadBackAtItsStartWhereNoHeadActionIsSet) {
  const Animation a = run(kGapUtt);
  std::vector<std::pair<double, double>> spans;
  for (const Action& x : a.actions)
    if (x.touches(51, 58)) spans.push_back({x.start, x.end});
  ASSERT_FALSE(spans.empty());
  const FacePose& first = a.tracks.frames[0];
  int free_frames = 0, moved_frames = 0;
  for (size_t f = 0; f < a.tracks.frames.size(); ++f) {
    const double t = a.tracks.time(static_cast<int>(f));
    const FacePose& p = a.tracks.frames[f];
    const bool covered = std::any_of(spans.begin(), spans.end(), [&](auto s) { return t > s.first && t < s.second; });
    if (covered) {
      moved_frames += std::abs(p.head_yaw_deg) + std::abs(p.head_pitch_deg) > 0.1;
      continue;
    }
    ++free_frames;
    EXPECT_FLOAT_EQ(p.head_yaw_deg, first.head_yaw_deg) << t;
    EXPECT_FLOAT_EQ(p.head_pitch_deg, first.head_pitch_deg) << t;
    EXPECT_FLOAT_EQ(p.head_roll_deg, first.head_roll_deg) << t;
  }
  EXPECT_FLOAT_EQ(first.head_yaw_deg, 0.f);
  EXPECT_GT(free_frames, 20);   // the long silence
  EXPECT_GT(moved_frames, 10);  // and the head did move elsewhere
}

TEST(Regulators, SpeakerStateLooksAwayAtTheStartSpeakerTurnLooksBack) {
  const Animation a = run(testing::julia());
  const auto away = by_rule(a, "speaker_state_gaze_away");
  ASSERT_EQ(away.size(), 1u);
  EXPECT_DOUBLE_EQ(away[0]->apex_start, a.utterance.speech_start());
  const FacePose& at_start = a.tracks.frames[static_cast<int>(std::round(0.4 * 25))];
  EXPECT_GT(at_start.gaze_yaw_deg, 3.0f);  // eyes left (AU61)
  EXPECT_GT(at_start.head_yaw_deg, 0.0f);  // and the head follows
  const auto keep = by_rule(a, "speaker_turn_keep_floor");
  ASSERT_EQ(keep.size(), 1u);  // after "prefers" (L-H%, not the last phrase)
  EXPECT_EQ(keep[0]->trigger.label, "L-H%");
  EXPECT_DOUBLE_EQ(keep[0]->apex_start, 1.076);
  EXPECT_TRUE(keep[0]->hold.count("eyes"));
  const auto yield = by_rule(a, "speaker_turn_yield");
  ASSERT_EQ(yield.size(), 1u);
  EXPECT_DOUBLE_EQ(yield[0]->apex_start, 1.780);
}

TEST(Regulators, EyesScanTheListenerAtRandomOutsideGazeActions) {
  const std::string utt = ten_seconds("emotion neutral");
  const Animation a = run(utt);
  const auto scan = by_rule(a, "eye_scan");
  ASSERT_GT(scan.size(), 5u);
  for (const Action* s : scan) {
    for (const Action& g : a.actions) {
      if (g.rule == "eye_scan" || !(g.touches(61, 64) || g.hold.count("eyes"))) continue;
      EXPECT_TRUE(s->start >= g.end - 1e-9 || s->end <= g.start + 1e-9) << s->start << " vs " << g.rule;
    }
  }
  std::string other = utt;
  other.replace(other.find("seed 11"), 7, "seed 12");
  const Animation b = run(other);
  const auto scan2 = by_rule(b, "eye_scan");
  bool differ = scan2.size() != scan.size();
  for (size_t i = 0; !differ && i < scan.size(); ++i) differ = scan[i]->aus != scan2[i]->aus || scan[i]->end != scan2[i]->end;
  EXPECT_TRUE(differ);
}

TEST(Regulators, HeadMovementsThatEndInAPauseTakeTheWholePause) {
  // The head shift of phrase 1 returns 0.4 s after its end (0.8), inside the long silence: it
  // slows down to twice that (head.slow_at_pauses 2).
  const Animation a = run(kGapUtt);
  EXPECT_NEAR(by_rule(a, "head_shift_odd_phrase")[0]->end, 0.8 + 2 * 0.4, 1e-9);
  const Animation fast = run(kGapUtt, {}, "set head.slow_at_pauses 1\n");
  EXPECT_NEAR(by_rule(fast, "head_shift_odd_phrase")[0]->end, 0.8 + 0.4, 1e-9);
}

// --------------------------------------------------------------------------- emotion
TEST(Emotion, SadSpeakersMoveLessThanFrightenedOnes) {
  for (double i : {0.5, 0.9}) {
    const std::string v = std::to_string(i);
    const Animation sad = run(ten_seconds("emotion sadness " + v));
    const Animation fear = run(ten_seconds("emotion fear " + v));
    const size_t sad_moves = sad.actions.size() - by_channel(sad, Channel::Lips).size();
    const size_t fear_moves = fear.actions.size() - by_channel(fear, Channel::Lips).size();
    EXPECT_LT(sad.actions.size(), fear.actions.size()) << i;
    EXPECT_LT(sad_moves, fear_moves) << i;
    if (i > 0.8) {
      // Sad nods are smaller (gated by the movement factor), or dropped.
      auto amplitude = [](const Animation& a) {
        double s = 0;
        for (const Action* x : by_rule(a, "nod_on_accent")) s += x->peak();
        return s;
      };
      EXPECT_LT(amplitude(sad), 0.5 * amplitude(fear));
    }
  }
}

TEST(Emotion, BaseExpressionWithOnsetApexOffsetScaledByIntensity) {
  const Animation a = run(testing::julia("emotion happiness 0.5"));
  const auto e = by_rule(a, "emotion_happiness");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_NEAR(e[0]->aus.at(12), 0.5, 1e-9);  // 0..1 at intensity 0.5
  EXPECT_NEAR(e[0]->aus.at(6), 0.35, 1e-9);  // 0..0.7
  EXPECT_DOUBLE_EQ(e[0]->start, 0.0);  // onset 0.3 from the utterance start, longer than the lead-in
  EXPECT_DOUBLE_EQ(e[0]->apex_start, 0.3);  // so it overlaps the start of speech (0.22)
  EXPECT_DOUBLE_EQ(e[0]->end, 2.228);
  EXPECT_NEAR(e[0]->end - e[0]->apex_end, 0.5, 1e-9);
  // Happiness smiles: AU12 is up in the tracks mid-utterance.
  EXPECT_GT(a.tracks.frames[32].au[12], 0.3f);  // 'aa of POPcorn (rounded vowels narrow the smile)
  const Animation strong = run(testing::julia("emotion happiness 1"));
  EXPECT_NEAR(by_rule(strong, "emotion_happiness")[0]->aus.at(12), 1.0, 1e-9);
  EXPECT_TRUE(by_channel(run(testing::julia()), Channel::Emotion).empty());
}

TEST(Emotion, NeverMovesOrChangesAccents) {
  const Animation n = run(testing::julia());
  for (const char* e : {"emotion happiness 0.9", "emotion surprise 1", "emotion fear 0.8"}) {
    const Animation x = run(testing::julia(e));
    std::vector<std::string> tn, tx;
    for (const Action* a : by_rule(n, "brow_raise_on_accent")) tn.push_back(a->trigger.label + a->trigger.word);
    for (const Action* a : by_rule(x, "brow_raise_on_accent")) tx.push_back(a->trigger.label + a->trigger.word);
    EXPECT_EQ(tn, tx) << e;
    for (size_t w = 0; w < n.utterance.words.size(); ++w) EXPECT_EQ(n.utterance.words[w].accent, x.utterance.words[w].accent);
  }
}

// --------------------------------------------------------------------------- lips
const Action* lips_on(const Animation& a, const std::string& phone, int nth = 0) {
  for (const Action& x : a.actions)
    if (x.channel == Channel::Lips && x.trigger.label == phone && nth-- == 0) return &x;
  return nullptr;
}

TEST(Lips, SpeechreadingClusters) {
  const Animation a = run(R"(( fab 0.0 0.6 ) L-L%
( wish 0.6 1.2 ) L-L%
phonemes
f 0.0 0.2
'ae 0.2 0.4
b 0.4 0.6
w 0.6 0.8
'ih 0.8 1.0
sh 1.0 1.2
)");
  EXPECT_GT(lips_on(a, "b")->aus.at(24), 0.4);   // lips together
  EXPECT_GT(lips_on(a, "f")->aus.at(28), 0.2);   // lower lip to teeth
  EXPECT_GT(lips_on(a, "w")->aus.at(18), 0.5);   // rounding
  EXPECT_GT(lips_on(a, "sh")->aus.at(22), 0.4);  // lips forward
  EXPECT_GT(lips_on(a, "ae")->aus.at(26), 0.3);  // jaw opening
}

TEST(Lips, LookAheadRoundsSBeforeUwButNotBeforeIy) {
  const char* fmt = R"(( soup 0.0 0.6 ) L-L%
phonemes
s 0.0 0.2
'%s 0.2 0.4
p 0.4 0.6
)";
  auto with = [&](const char* v) {
    char b[256];
    std::snprintf(b, sizeof b, fmt, v);
    return run(b);
  };
  const Animation uw = with("uw"), iy = with("iy");
  const Action* s_uw = lips_on(uw, "s");
  const Action* s_iy = lips_on(iy, "s");
  ASSERT_TRUE(s_uw && s_iy);
  EXPECT_NEAR(s_uw->aus.at(18), 0.7 * 0.85, 1e-6);
  EXPECT_EQ(s_iy->aus.count(18), 0u);
  // p is not deformable: it keeps its own shape after uw (no pucker beyond what relaxation leaves).
  const Action* p_uw = lips_on(uw, "p");
  EXPECT_LT(p_uw->aus.count(18) ? p_uw->aus.at(18) : 0.0, 0.7 * 0.85 - 0.1);
}

TEST(Lips, GeometricConstraintsOpenLessBetweenClosedLips) {
  auto jaw = [](const char* c) {
    char b[256];
    std::snprintf(b, sizeof b, "( x 0.0 0.9 ) L-L%%\nphonemes\n%s 0.0 0.3\n'aa 0.3 0.6\n%s 0.6 0.9\n", c, c);
    return lips_on(run(b), "aa")->aus.at(26);
  };
  EXPECT_NEAR(jaw("t"), 0.5, 1e-6);
  EXPECT_NEAR(jaw("p"), 0.5 * 0.75, 1e-6);
}

TEST(Lips, TemporalConstraintCarriesAnUnrelaxedPostureOver) {
  auto t_pucker = [](double t_len) {
    char b[256];
    std::snprintf(b, sizeof b, "( x 0.0 %.3f ) L-L%%\nphonemes\n'uw 0.0 0.3\nt 0.3 %.3f\naa %.3f %.3f\n",
                  0.6 + t_len, 0.3 + t_len, 0.3 + t_len, 0.6 + t_len);
    const Animation a = run(b);  // keep the animation alive while its actions are read
    const Action* t = lips_on(a, "t");
    return t && t->aus.count(18) ? t->aus.at(18) : 0.0;
  };
  EXPECT_GT(t_pucker(0.03), 0.3);   // 30 ms cannot relax a 0.12 s rounding
  EXPECT_DOUBLE_EQ(t_pucker(0.2), 0.0);
}

TEST(Lips, ClusteringChangesWithSpeechRate) {
  auto make = [](const char* rate) {
    return std::string("rate ") + rate + "\n( thou 0.0 0.5 ) L-L%\nphonemes\nth 0.0 0.2\n'aw 0.2 0.5\n";
  };
  const Animation slow = run(make("slow"));
  const Animation fast = run(make("fast"));
  EXPECT_EQ(lips_on(slow, "th")->rule, "lips_tongue_teeth");
  EXPECT_EQ(lips_on(fast, "th")->rule, "lips_fast_dental");
  // The diphthong aw is two targets (aa then uw) at slow rates and one at fast.
  ASSERT_NE(lips_on(slow, "aw", 1), nullptr);
  EXPECT_GT(lips_on(slow, "aw", 1)->aus.at(18), lips_on(slow, "aw", 0)->aus.count(18) ? lips_on(slow, "aw", 0)->aus.at(18) : 0);
  EXPECT_EQ(lips_on(fast, "aw", 1), nullptr);
  // Short vowels open less than long ones.
  const Animation shortv = run("( ta 0.0 0.2 ) L-L%\nphonemes\nt 0.0 0.1\n'aa 0.1 0.2\n");
  const Animation longv = run("( ta 0.0 0.4 ) L-L%\nphonemes\nt 0.0 0.1\n'aa 0.1 0.4\n");
  EXPECT_LT(lips_on(shortv, "aa")->aus.at(26), lips_on(longv, "aa")->aus.at(26));
}

TEST(Lips, PosturesCrossFade) {
  const Animation a = run(testing::julia());
  const auto l = by_channel(a, Channel::Lips);
  for (size_t i = 0; i + 1 < l.size(); ++i) {
    EXPECT_LE(l[i]->start, l[i]->apex_start);
    EXPECT_LE(l[i]->apex_end, l[i]->end);
    if (std::abs(l[i]->end - l[i + 1]->apex_start) < 1e-9) {
      EXPECT_NEAR(l[i]->apex_end, l[i + 1]->start, 1e-9);
    }
  }
}

// --------------------------------------------------------------------------- channels, profiles, determinism
// Periodic blinks and eye scanning are planned on the channels left on: `planned` leaves them out.
std::vector<std::string> signature(const Animation& a, std::optional<Channel> without = std::nullopt,
                                   bool planned = true) {
  std::vector<std::string> s;
  for (const Action& x : a.actions) {
    if (without && x.channel == *without) continue;
    if (!planned && (x.channel == Channel::Manipulator || x.rule == "eye_scan")) continue;
    std::ostringstream o;
    o << to_string(x.channel) << x.rule << x.start << x.apex_start << x.apex_end << x.end;
    for (auto [au, v] : x.aus) o << au << ":" << v;
    s.push_back(o.str());
  }
  return s;
}

TEST(Channels, DisableRemovesOneChannelAndNothingElse) {
  const std::string utt = ten_seconds("emotion happiness 0.6");
  const char* profile = "blink_period 2.0\n";  // so that the manipulators have work to do
  const Animation all = run(utt, {}, "", profile);
  for (int c = 0; c < kChannelCount; ++c) {
    const Channel ch = static_cast<Channel>(c);
    ASSERT_FALSE(by_channel(all, ch).empty()) << to_string(ch);
    AnimateOptions o;
    o.disabled_channels = {to_string(ch)};
    const Animation off = run(utt, o, "", profile);
    EXPECT_TRUE(by_channel(off, ch).empty());
    EXPECT_EQ(signature(off, std::nullopt, false), signature(all, ch, false)) << to_string(ch);
    // The periodic blinks fill what the channel's blinks left: the period still holds.
    if (ch != Channel::Manipulator) {
      double last = 0;
      for (const Action* b : blinks(off)) {
        EXPECT_LE(b->start - last, 2.0 + 1e-9) << to_string(ch);
        last = b->start;
      }
    }
  }
  AnimateOptions only;
  only.only_channels = {"lips"};
  const Animation l = run(utt, only, "", profile);
  EXPECT_EQ(by_channel(l, Channel::Lips).size(), l.actions.size());
  EXPECT_EQ(l.actions.size(), by_channel(all, Channel::Lips).size());
  AnimateOptions bad;
  bad.disabled_channels = {"eyebrows"};
  EXPECT_THROW(run(utt, bad), InputError);
}

TEST(Profiles, ChangeTiming) {
  const std::string utt = ten_seconds("emotion neutral");
  auto mean_onset = [](const Animation& a, const char* rule) {
    double s = 0;
    const auto v = by_rule(a, rule);
    for (const Action* x : v) s += x->apex_start - x->start;
    return s / v.size();
  };
  const Animation d = run(utt, {}, "", read_text_file(data_file("profiles/default.profile")));
  const Animation e = run(utt, {}, "", read_text_file(data_file("profiles/expressive.profile")));
  const Animation r = run(utt, {}, "", read_text_file(data_file("profiles/reserved.profile")));
  EXPECT_LT(mean_onset(e, "brow_raise_on_accent"), mean_onset(d, "brow_raise_on_accent"));
  EXPECT_LT(mean_onset(d, "brow_raise_on_accent"), mean_onset(r, "brow_raise_on_accent"));
  // The reserved speaker does not nod; the expressive one raises the brows higher.
  EXPECT_TRUE(by_rule(r, "nod_on_accent").empty());
  EXPECT_GT(by_rule(e, "brow_raise_on_accent")[0]->aus.at(1), by_rule(d, "brow_raise_on_accent")[0]->aus.at(1));
  // Blink period: more periodic blinks for the expressive speaker over a long stretch.
  const std::string pa = pa_utterance(80);
  auto periodic = [&](const char* profile) {
    return by_channel(run(pa, {}, "", read_text_file(data_file(std::string("profiles/") + profile + ".profile"))),
                      Channel::Manipulator).size();
  };
  EXPECT_GT(periodic("expressive"), periodic("default"));
  EXPECT_GT(periodic("default"), periodic("reserved"));
}

TEST(Profiles, MalformedProfilesNameTheLine) {
  struct Case {
    const char* text;
    const char* where;
    const char* what;
  };
  for (const Case& c : {Case{"blink_period -1\n", "p.profile:1:14", "must be positive"},
                        Case{"\nmarked_accents H* X*\n", "p.profile:2:19", "unknown pitch accent 'X*'"},
                        Case{"gain brow\n", "p.profile:1:6", "missing value"},
                        Case{"speed 3\n", "p.profile:1:1", "unknown profile statement"}}) {
    try {
      parse_profile(c.text, "p.profile");
      ADD_FAILURE() << c.text;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(c.where, 0), 0u) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.what), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(find_profile("no_such_speaker"), InputError);
}

TEST(Determinism, IdenticalInputGivesIdenticalOutput) {
  const std::string utt = ten_seconds("emotion fear 0.6");
  const Animation a = run(utt), b = run(utt);
  EXPECT_EQ(actions_json(a), actions_json(b));
  EXPECT_EQ(tracks_csv(a), tracks_csv(b));
  EXPECT_EQ(timeline_svg(a), timeline_svg(b));
}

// --------------------------------------------------------------------------- attenuation
TEST(Attenuation, ConflictingChannelsWeakenButNeverRemoveEachOther) {
  const RuleSet rules = load_rule_set();
  auto act = [](Channel c, int au, double v) {
    Action a;
    a.channel = c;
    a.aus[au] = v;
    a.start = 0.1;
    a.apex_start = 0.2;
    a.apex_end = 0.8;
    a.end = 0.9;
    return a;
  };
  const double k = rules.region_of(54)->attenuate;
  // A nod (conversational) during a slow turn (regulator): both weaken by 1/(1+K).
  const AuTracks t = build_tracks({act(Channel::Conversational, 54, 0.4), act(Channel::Regulator, 51, 0.4)}, rules, 1.0, 20);
  EXPECT_NEAR(t.frames[10].au[54], 0.4 / (1 + k), 1e-6);
  EXPECT_NEAR(t.frames[10].au[51], 0.4 / (1 + k), 1e-6);
  EXPECT_GT(t.frames[10].au[54], 0.1f);
  EXPECT_NEAR(t.frames[10].head_yaw_deg, rules.au_range_deg.at(51) * 0.4 / (1 + k), 1e-4);
  EXPECT_NEAR(t.frames[10].head_pitch_deg, -rules.au_range_deg.at(54) * 0.4 / (1 + k), 1e-4);
  // The same channel adds without attenuation; AUs outside the regions always add.
  const AuTracks same = build_tracks({act(Channel::Conversational, 54, 0.2), act(Channel::Conversational, 54, 0.2)}, rules, 1.0, 20);
  EXPECT_NEAR(same.frames[10].au[54], 0.4, 1e-6);
  const AuTracks brows = build_tracks({act(Channel::Conversational, 1, 0.3), act(Channel::Emotion, 1, 0.3)}, rules, 1.0, 20);
  EXPECT_NEAR(brows.frames[10].au[1], 0.6, 1e-6);
  // A hold (gaze at the listener) weakens the head movement, never to zero.
  Action hold = act(Channel::Regulator, 51, 0.0);
  hold.aus.clear();
  hold.hold = {"head"};
  const AuTracks held = build_tracks({act(Channel::Conversational, 54, 0.4), hold}, rules, 1.0, 20);
  EXPECT_NEAR(held.frames[10].au[54], 0.4 * (1 - rules.region_of(54)->hold), 1e-6);
  EXPECT_GT(held.frames[10].au[54], 0.0f);
  // Outside the envelope nothing is left; ramps are in between.
  EXPECT_FLOAT_EQ(t.frames[1].au[54], 0.f);
  EXPECT_GT(t.frames[3].au[54], 0.f);
  EXPECT_LT(t.frames[3].au[54], t.frames[10].au[54]);
}

}  // namespace
}  // namespace mien::anim

namespace mien::anim {
namespace {
TEST(Rate, EstimatedFromPhonemesPerSecondWhenNotGiven) {
  const RuleSet rules = load_rule_set();
  auto with_phone_length = [&](double d) {
    std::ostringstream s;
    s << "( x 0.0 " << 8 * d << " ) L-L%\nphonemes\n";
    for (int i = 0; i < 8; ++i) s << (i % 2 ? "aa " : "t ") << i * d << " " << (i + 1) * d << "\n";
    return speech_rate(parse_utterance(s.str(), "r.utt"), rules);
  };
  EXPECT_EQ(with_phone_length(0.15), SpeechRate::Slow);    // 6.7 phonemes/s
  EXPECT_EQ(with_phone_length(0.08), SpeechRate::Normal);  // 12.5 phonemes/s
  EXPECT_EQ(with_phone_length(0.05), SpeechRate::Fast);    // 20 phonemes/s
  // A `rate` line wins over the estimate.
  EXPECT_EQ(speech_rate(parse_utterance("rate slow\n( x 0.0 0.1 ) L-L%\nphonemes\nt 0.0 0.05\naa 0.05 0.1\n", "r.utt"), rules),
            SpeechRate::Slow);
}
}  // namespace
}  // namespace mien::anim
