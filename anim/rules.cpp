#include "anim/rules.h"

#include <algorithm>
#include <sstream>

#include "anim/pose_limits.h"
#include "core/lines.h"
#include "core/error.h"
#include "core/files.h"

namespace mien::anim {

namespace {

const std::vector<std::string> kChannelNames = {"lips",      "conversational", "punctuator",
                                                "regulator", "manipulator",    "emotion"};
const char* const kLevelNames[] = {"phoneme", "syllable", "word", "phrase", "utterance"};
const char* const kTriggerNames[] = {"accent", "boundary", "pause", "phoneme", "phrase",
                                     "word",   "utterance", "period", "scan",   "emotion"};
const char* const kAnchorNames[] = {"span", "start", "end", "pause", "blink", "viseme", "utterance"};

// Every setting a rule file may set; a typo is an error, not a silently ignored line.
const char* const kSettingKeys[] = {
    "rate.slow_below",     "rate.fast_above",      "sync.tolerance",     "blink.closing",
    "blink.closed",        "blink.opening",        "blink.min_gap",      "lips.lookahead",
    "lips.reach",          "lips.min_opening",     "lips.contract",      "lips.relax",
    "emotion.drop_below",  "scan.saccade",         "scan.min_amplitude", "head.slow_at_pauses",
    "emotion.blink_keep_above", "blink.before_start", "lips.accent",
};

std::optional<Level> parse_level(std::string_view s) {
  for (int i = 0; i < 5; ++i)
    if (s == kLevelNames[i]) return static_cast<Level>(i);
  return std::nullopt;
}

class RulesParser {
 public:
  RulesParser(RuleSet& set, std::string_view text, std::string file) : set_(set), text_(text), file_(std::move(file)) {}

  void run() {
    const auto lines = split_lines(text_);
    for (size_t li = 0; li < lines.size(); ++li) {
      at_ = {file_, static_cast<int>(li) + 1};
      const auto t = tokenize_line(lines[li], at_);
      if (t.empty()) continue;
      if (rule_)
        rule_line(t);
      else
        top_line(t);
    }
    if (rule_) throw InputError(file_, rule_->line, "rule '" + rule_->name + "' has no 'end'", 1);
  }

 private:
  [[noreturn]] void fail(const Token& t, const std::string& what) { fail_at(at_, t.column, what); }

  void need(const std::vector<Token>& t, size_t n, const char* usage) {
    if (t.size() < n) fail(t.back(), std::string("missing value: expected '") + usage + "'");
  }
  void exactly(const std::vector<Token>& t, size_t n, const char* usage) {
    need(t, n, usage);
    if (t.size() > n) fail(t[n], "unexpected '" + t[n].text + "' (expected '" + usage + "')");
  }

  int parse_au(const Token& t) {
    const std::string& s = t.text;
    if (s.size() < 3 || (s[0] != 'A' && s[0] != 'a') || (s[1] != 'U' && s[1] != 'u'))
      fail(t, "expected an action unit like AU12, got '" + s + "'");
    Token num{s.substr(2), t.column + 2};
    const auto v = parse_unsigned(num, at_, "the AU number");
    if (v < 1 || v > 64) fail(t, "no such action unit '" + s + "' (AU1..AU64)");
    return static_cast<int>(v);
  }

  double intensity_value(const Token& t) {
    const double v = parse_number(t, at_, "an intensity");
    if (v < 0 || v > 1) fail(t, "intensity " + t.text + " is outside 0..1");
    return v;
  }

  double seconds(const Token& t, const char* what) {
    const double v = parse_number(t, at_, what);
    if (v < 0) fail(t, std::string(what) + " must not be negative");
    return v;
  }

  void top_line(const std::vector<Token>& t) {
    const std::string& k = t[0].text;
    if (k == "rule") {
      exactly(t, 2, "rule NAME");
      rule_ = Rule{};
      rule_->name = t[1].text;
      rule_->file = file_;
      rule_->line = at_.line;
      seen_channel_ = seen_on_ = false;
    } else if (k == "delete") {
      exactly(t, 2, "delete NAME");
      auto it = std::find_if(set_.rules.begin(), set_.rules.end(), [&](const Rule& r) { return r.name == t[1].text; });
      if (it == set_.rules.end()) fail(t[1], "no rule named '" + t[1].text + "' to delete");
      set_.rules.erase(it);
    } else if (k == "set") {
      exactly(t, 3, "set KEY NUMBER");
      bool known = false;
      for (const char* key : kSettingKeys) known = known || t[1].text == key;
      if (!known) fail(t[1], "unknown setting '" + t[1].text + "'");
      const double v = parse_number(t[2], at_, "the setting");
      const bool positive = (t[1].text.rfind("blink.", 0) == 0 && t[1].text != "blink.before_start") || t[1].text == "scan.saccade" || t[1].text == "lips.reach";
      if (positive ? v <= 0 : v < 0)
        fail(t[2], "setting '" + t[1].text + "' must be " + (positive ? "positive" : "zero or more"));
      set_.settings[t[1].text] = v;
    } else if (k == "range") {
      exactly(t, 3, "range AUn DEGREES");
      const int au = parse_au(t[1]);
      if (!((au >= 51 && au <= 58) || (au >= 61 && au <= 64)))
        fail(t[1], "ranges in degrees are for head (AU51-58) and eye (AU61-64) units");
      const double deg = seconds(t[2], "the range");
      // How far the rules turn at intensity 1 stays within what the joint can (pose_limits.tsv).
      const PoseLimits& limits = default_pose_limits();
      if (const double* limit = limits.of(au); limit && deg > *limit) {
        std::ostringstream ss;
        ss << "range " << t[1].text << " " << t[2].text << " is beyond the anatomical limit of " << *limit
           << " degrees (" << limits.where(au) << ")";
        fail(t[2], ss.str());
      }
      set_.au_range_deg[au] = deg;
    } else if (k == "region") {
      need(t, 3, "region NAME AUa ... attenuate K [hold H] [headroom R] [lead CHANNEL]");
      Region r;
      r.name = t[1].text;
      for (size_t i = 2; i < t.size(); ++i) {
        const std::string& key = t[i].text;
        if (key == "lead") {
          if (i + 1 >= t.size()) fail(t[i], "missing channel after 'lead'");
          auto c = parse_channel(t[i + 1].text);
          if (!c) fail(t[i + 1], "unknown channel '" + t[i + 1].text + "'");
          r.lead = static_cast<int>(*c);
          ++i;
        } else if (key == "attenuate" || key == "hold" || key == "headroom") {
          if (i + 1 >= t.size()) fail(t[i], "missing value after '" + key + "'");
          const double v = parse_number(t[i + 1], at_, key.c_str());
          if (v < 0) fail(t[i + 1], key + " must not be negative");
          if (key == "hold" && v >= 1) fail(t[i + 1], "hold must be in 0..1 (below 1: never removes a movement)");
          if (key == "headroom" && v >= 1) fail(t[i + 1], "headroom must be below 1 (the emotion keeps the rest)");
          (key == "hold" ? r.hold : key == "headroom" ? r.headroom : r.attenuate) = v;
          ++i;
        } else {
          r.aus.insert(parse_au(t[i]));
        }
      }
      if (r.aus.empty()) fail(t[1], "region '" + r.name + "' names no AUs");
      for (int au : r.aus)
        for (const Region& o : set_.regions)
          if (o.name != r.name && o.aus.count(au))
            fail(t[1], "AU" + std::to_string(au) + " is already in region '" + o.name + "'");
      auto it = std::find_if(set_.regions.begin(), set_.regions.end(), [&](const Region& x) { return x.name == r.name; });
      if (it != set_.regions.end())
        *it = r;
      else
        set_.regions.push_back(r);
    } else if (k == "yield") {
      const char* usage = "yield AUa ... to AUb [of CHANNEL] by F";
      need(t, 6, usage);
      Yield y;
      size_t i = 1;
      for (; i < t.size() && t[i].text != "to"; ++i) y.aus.insert(parse_au(t[i]));
      if (y.aus.empty()) fail(t[1], "expected the AUs that yield before 'to'");
      if (i + 1 >= t.size()) fail(t.back(), std::string("expected '") + usage + "'");
      y.to = parse_au(t[i + 1]);
      if (y.aus.count(y.to)) fail(t[i + 1], t[i + 1].text + " cannot yield to itself");
      i += 2;
      if (i + 1 < t.size() && t[i].text == "of") {
        auto c = parse_channel(t[i + 1].text);
        if (!c) fail(t[i + 1], "unknown channel '" + t[i + 1].text + "'");
        y.of = static_cast<int>(*c);
        i += 2;
      }
      if (i + 1 >= t.size() || t[i].text != "by") fail(t[std::min(i, t.size() - 1)], std::string("expected '") + usage + "'");
      if (i + 2 < t.size()) fail(t[i + 2], "unexpected '" + t[i + 2].text + "' (expected '" + usage + "')");
      y.factor = parse_number(t[i + 1], at_, "the yield factor");
      if (y.factor <= 0 || y.factor > 10) fail(t[i + 1], "the yield factor must be in (0, 10]");
      set_.yields.push_back(y);
    } else if (k == "opening") {
      need(t, 2, "opening AUa ...");
      set_.opening_aus.clear();
      for (size_t i = 1; i < t.size(); ++i) set_.opening_aus.insert(parse_au(t[i]));
    } else if (k == "geometric") {
      exactly(t, 4, "geometric AUa AUb FACTOR");
      GeometricConstraint g{parse_au(t[1]), parse_au(t[2]), intensity_value(t[3])};
      auto it = std::find_if(set_.geometric.begin(), set_.geometric.end(),
                             [&](const GeometricConstraint& x) { return x.au_a == g.au_a && x.au_b == g.au_b; });
      if (it != set_.geometric.end())
        *it = g;
      else
        set_.geometric.push_back(g);
    } else if (k == "diphthong") {
      need(t, 5, "diphthong PHONE FIRST SECOND FRACTION [at RATE ...]");
      DiphthongSplit d;
      d.phone = phone_name(t[1]);
      d.first = phone_name(t[2]);
      d.second = phone_name(t[3]);
      d.fraction = parse_number(t[4], at_, "the split fraction");
      if (d.fraction <= 0 || d.fraction >= 1) fail(t[4], "the split fraction must be between 0 and 1");
      if (t.size() > 5) {
        if (t[5].text != "at") fail(t[5], "expected 'at RATE ...', got '" + t[5].text + "'");
        need(t, 7, "at RATE ...");
        for (size_t i = 6; i < t.size(); ++i) {
          auto r = parse_rate(t[i].text);
          if (!r) fail(t[i], "unknown speech rate '" + t[i].text + "' (slow, normal, fast)");
          d.rates.insert(*r);
        }
      }
      auto it = std::find_if(set_.diphthongs.begin(), set_.diphthongs.end(),
                             [&](const DiphthongSplit& x) { return x.phone == d.phone; });
      if (it != set_.diphthongs.end())
        *it = d;
      else
        set_.diphthongs.push_back(d);
    } else if (k == "end") {
      fail(t[0], "'end' without 'rule'");
    } else {
      fail(t[0], "unknown statement '" + k + "' (rule, delete, set, range, region, yield, opening, geometric, diphthong)");
    }
  }

  std::string phone_name(const Token& t) {
    if (t.text == "vowel" || t.text == "consonant" || t.text == "silence" || t.text == "any") return t.text;
    auto p = lookup_phone(t.text, PhoneSet::Dectalk);
    if (!p) fail(t, "unknown phoneme '" + t.text + "' (DECtalk notation)");
    return p->name;
  }

  void rule_line(const std::vector<Token>& t) {
    Rule& r = *rule_;
    const std::string& k = t[0].text;
    if (k == "end") {
      exactly(t, 1, "end");
      finish_rule(t[0]);
    } else if (k == "channel") {
      exactly(t, 2, "channel NAME");
      auto c = parse_channel(t[1].text);
      if (!c) fail(t[1], "unknown channel '" + t[1].text + "' (lips, conversational, punctuator, regulator, manipulator, emotion)");
      r.channel = *c;
      seen_channel_ = true;
    } else if (k == "level") {
      level_field(r, t);
    } else if (k == "on") {
      trigger_field(r, t);
    } else if (k == "when") {
      condition_field(r, t);
    } else if (k == "aus") {
      aus_field(r, t);
    } else if (k == "gain") {
      exactly(t, 2, "gain NAME");
      r.gain = t[1].text;
    } else if (k == "timing") {
      timing_field(r, t);
    } else if (k == "hold") {
      need(t, 2, "hold REGION ...");
      for (size_t i = 1; i < t.size(); ++i) {
        if (t[i].text != "head" && t[i].text != "eyes" && t[i].text != "lips") fail(t[i], "can hold head, eyes or lips, not '" + t[i].text + "'");
        r.hold.insert(t[i].text);
      }
    } else if (k == "deformable") {
      exactly(t, 2, "deformable yes|no");
      if (t[1].text != "yes" && t[1].text != "no") fail(t[1], "expected yes or no");
      r.deformable = t[1].text == "yes";
    } else if (k == "contract") {
      exactly(t, 2, "contract SECONDS");
      r.contract = seconds(t[1], "contract");
    } else if (k == "relax") {
      exactly(t, 2, "relax SECONDS");
      r.relax = seconds(t[1], "relax");
    } else if (k == "movement") {
      exactly(t, 2, "movement FACTOR");
      r.movement = seconds(t[1], "movement");
    } else if (k == "blink_period") {
      exactly(t, 2, "blink_period FACTOR");
      r.blink_period = seconds(t[1], "blink_period");
      if (r.blink_period <= 0) fail(t[1], "blink_period must be positive");
    } else if (k == "fixation") {
      exactly(t, 3, "fixation MIN MAX");
      r.fixation_min = seconds(t[1], "fixation");
      r.fixation_max = seconds(t[2], "fixation");
      if (r.fixation_min <= 0.05 || r.fixation_max < r.fixation_min) fail(t[1], "fixation needs 0.05 < MIN <= MAX");
    } else if (k == "rule") {
      fail(t[0], "rule '" + r.name + "' (line " + std::to_string(r.line) + ") is not closed with 'end'");
    } else {
      fail(t[0], "unknown rule field '" + k +
                     "' (channel, level, on, when, aus, gain, timing, hold, deformable, contract, relax, movement, "
                     "blink_period, fixation, end)");
    }
  }

  // `level ...` of a rule.
  void level_field(Rule& r, const std::vector<Token>& t) {
    need(t, 2, "level LEVEL [RATE:LEVEL ...]");
    auto l = parse_level(t[1].text);
    if (!l) fail(t[1], "unknown level '" + t[1].text + "' (phoneme, syllable, word, phrase, utterance)");
    r.level = *l;
    for (size_t i = 2; i < t.size(); ++i) {
      const auto colon = t[i].text.find(':');
      if (colon == std::string::npos) fail(t[i], "expected RATE:LEVEL like slow:syllable, got '" + t[i].text + "'");
      auto rate = parse_rate(t[i].text.substr(0, colon));
      auto lv = parse_level(t[i].text.substr(colon + 1));
      if (!rate) fail(t[i], "unknown speech rate in '" + t[i].text + "' (slow, normal, fast)");
      if (!lv) fail(t[i], "unknown level in '" + t[i].text + "'");
      r.level_at_rate[*rate] = *lv;
    }
  }

  // `on ...` of a rule.
  void trigger_field(Rule& r, const std::vector<Token>& t) {
    need(t, 2, "on TRIGGER [LABEL ...]");
    int kind = -1;
    for (int i = 0; i < 10; ++i)
      if (t[1].text == kTriggerNames[i]) kind = i;
    if (kind < 0)
      fail(t[1], "unknown trigger '" + t[1].text +
                     "' (accent, boundary, pause, phoneme, phrase, word, utterance, period, scan, emotion)");
    r.trigger = static_cast<TriggerKind>(kind);
    r.labels.clear();
    for (size_t i = 2; i < t.size(); ++i) {
      if (t[i].text == "any") continue;
      r.labels.push_back(label(r.trigger, t[i]));
    }
    seen_on_ = true;
  }

  // `when ...` of a rule.
  void condition_field(Rule& r, const std::vector<Token>& t) {
    need(t, 3, "when emotion|rate|position|intensity ...");
    Condition c;
    const std::string& what = t[1].text;
    size_t i = 2;
    if (what == "intensity") {
      exactly(t, 4, "when intensity >=|<=|>|< NUMBER");
      c.kind = Condition::Kind::Intensity;
      c.op = t[2].text;
      if (c.op != ">=" && c.op != "<=" && c.op != ">" && c.op != "<") fail(t[2], "expected >= <= > or <, got '" + c.op + "'");
      c.threshold = intensity_value(t[3]);
    } else {
      if (what == "emotion")
        c.kind = Condition::Kind::Emotion;
      else if (what == "rate")
        c.kind = Condition::Kind::Rate;
      else if (what == "position")
        c.kind = Condition::Kind::Position;
      else
        fail(t[1], "unknown condition '" + what + "' (emotion, rate, position, intensity)");
      if (t[i].text == "not") {
        c.negate = true;
        ++i;
      }
      if (i >= t.size()) fail(t.back(), "missing value after '" + t.back().text + "'");
      for (; i < t.size(); ++i) {
        const std::string& v = t[i].text;
        const bool ok = c.kind == Condition::Kind::Emotion ? parse_emotion(v).has_value()
                        : c.kind == Condition::Kind::Rate  ? parse_rate(v).has_value()
                                                           : (v == "first" || v == "last" || v == "middle" ||
                                                              v == "odd" || v == "even" || v == "only");
        if (!ok) fail(t[i], "unknown " + what + " '" + v + "'");
        c.values.push_back(v);
      }
    }
    r.conditions.push_back(c);
  }

  // `aus ...` of a rule.
  void aus_field(Rule& r, const std::vector<Token>& t) {
    need(t, 3, "aus AUn V ...");
    r.aus.clear();
    for (size_t i = 1; i < t.size(); i += 2) {
      const int au = parse_au(t[i]);
      if (i + 1 >= t.size()) fail(t[i], "missing intensity after " + t[i].text);
      const Token& v = t[i + 1];
      AuValue a;
      a.au = au;
      const auto dots = v.text.find("..");
      if (dots != std::string::npos) {
        a.at_zero = intensity_value({v.text.substr(0, dots), v.column});
        a.at_one = intensity_value({v.text.substr(dots + 2), v.column + static_cast<int>(dots) + 2});
      } else {
        a.at_zero = a.at_one = intensity_value(v);
      }
      for (const AuValue& o : r.aus)
        if (o.au == au) fail(t[i], t[i].text + " is given twice");
      r.aus.push_back(a);
    }
  }

  // `timing ...` of a rule.
  void timing_field(Rule& r, const std::vector<Token>& t) {
    need(t, 2, "timing ANCHOR [onset S] [apex S] [offset S]");
    int a = -1;
    for (int i = 0; i < 7; ++i)
      if (t[1].text == kAnchorNames[i]) a = i;
    if (a < 0) fail(t[1], "unknown timing '" + t[1].text + "' (span, start, end, pause, blink, viseme, utterance)");
    r.timing = Timing{};
    r.timing.anchor = static_cast<Anchor>(a);
    r.timing.given = true;
    for (size_t i = 2; i < t.size(); i += 2) {
      if (i + 1 >= t.size()) fail(t[i], "missing value after '" + t[i].text + "'");
      if (t[i].text == "snap") {
        const std::string& v = t[i + 1].text;
        if (v == "phoneme") r.timing.snap = Snap::Phoneme;
        else if (v == "syllable") r.timing.snap = Snap::Syllable;
        else if (v == "word") r.timing.snap = Snap::Word;
        else if (v == "none") r.timing.snap = Snap::None;
        else fail(t[i + 1], "unknown snap '" + v + "' (phoneme, syllable, word, none)");
        continue;
      }
      const double v = seconds(t[i + 1], t[i].text.c_str());
      if (t[i].text == "onset")
        r.timing.onset = v;
      else if (t[i].text == "apex")
        r.timing.apex = v;
      else if (t[i].text == "offset")
        r.timing.offset = v;
      else
        fail(t[i], "unknown timing field '" + t[i].text + "' (onset, apex, offset, snap)");
    }
    if (r.timing.anchor == Anchor::Pause && r.timing.onset + r.timing.offset > 1.0)
      fail(t[1], "pause timing: onset + offset are fractions of the pause and must not exceed 1");
  }

  std::string label(TriggerKind kind, const Token& t) {
    switch (kind) {
      case TriggerKind::Accent: {
        auto a = canonical_accent(t.text);
        if (!a) fail(t, "unknown pitch accent '" + t.text + "'");
        return *a;
      }
      case TriggerKind::Boundary: {
        auto b = canonical_tone(t.text);
        if (!b) fail(t, "unknown boundary tone '" + t.text + "'");
        return *b;
      }
      case TriggerKind::Pause:
        if (!parse_pause_type(t.text)) fail(t, "unknown pause type '" + t.text + "'");
        return t.text;
      case TriggerKind::Phoneme:
        return phone_name(t);
      case TriggerKind::Utterance:
        if (t.text != "start" && t.text != "end") fail(t, "utterance trigger is 'start' or 'end', not '" + t.text + "'");
        return t.text;
      case TriggerKind::Emotion:
        if (!parse_emotion(t.text)) fail(t, "unknown emotion '" + t.text + "'");
        return t.text;
      default:
        fail(t, "this trigger takes no labels");
    }
  }

  void finish_rule(const Token& end_tok) {
    Rule& r = *rule_;
    if (!seen_channel_) fail(end_tok, "rule '" + r.name + "' has no 'channel'");
    if (!seen_on_) fail(end_tok, "rule '" + r.name + "' has no 'on' trigger");
    if (!r.timing.given) {
      if (r.channel == Channel::Lips)
        r.timing.anchor = Anchor::Viseme;
      else if (r.trigger != TriggerKind::Scan)
        fail(end_tok, "rule '" + r.name + "' has no 'timing'");
    }
    if (r.timing.anchor == Anchor::Viseme && r.channel != Channel::Lips)
      fail(end_tok, "rule '" + r.name + "': 'timing viseme' is for lips rules only");
    if (r.channel == Channel::Lips && r.trigger != TriggerKind::Phoneme)
      fail(end_tok, "lips rule '" + r.name + "' must be 'on phoneme ...'");
    if (r.timing.anchor == Anchor::Pause && r.trigger != TriggerKind::Pause)
      fail(end_tok, "rule '" + r.name + "': 'timing pause' needs 'on pause'");
    if (r.aus.empty() && r.hold.empty() && r.channel != Channel::Lips && r.trigger != TriggerKind::Scan)
      fail(end_tok, "rule '" + r.name + "' sets no AUs and holds nothing");
    auto it = std::find_if(set_.rules.begin(), set_.rules.end(), [&](const Rule& x) { return x.name == r.name; });
    if (it != set_.rules.end())
      *it = r;  // replace in place: order (and so priority) stays
    else
      set_.rules.push_back(r);
    rule_.reset();
  }

  RuleSet& set_;
  std::string_view text_;
  std::string file_;
  SourcePos at_;
  std::optional<Rule> rule_;
  bool seen_channel_ = false, seen_on_ = false;
};

}  // namespace

std::string to_string(Channel c) { return kChannelNames[static_cast<int>(c)]; }
std::optional<Channel> parse_channel(std::string_view s) {
  for (int i = 0; i < kChannelCount; ++i)
    if (s == kChannelNames[i]) return static_cast<Channel>(i);
  return std::nullopt;
}
const std::vector<std::string>& channel_names() { return kChannelNames; }
std::string to_string(Level l) { return kLevelNames[static_cast<int>(l)]; }
std::string to_string(TriggerKind k) { return kTriggerNames[static_cast<int>(k)]; }

bool Rule::has_label(std::string_view l) const {
  return labels.empty() || std::find(labels.begin(), labels.end(), l) != labels.end();
}

double RuleSet::setting(const std::string& key) const {
  auto it = settings.find(key);
  if (it == settings.end()) {
    std::string where;
    for (const auto& f : files) where += (where.empty() ? "" : ", ") + f;
    throw InputError((where.empty() ? std::string("rules") : where) + ": setting '" + key +
                     "' is never set (add 'set " + key + " VALUE')");
  }
  return it->second;
}

const Rule* RuleSet::find(std::string_view name) const {
  for (const Rule& r : rules)
    if (r.name == name) return &r;
  return nullptr;
}

std::vector<const Rule*> RuleSet::channel_rules(Channel c) const {
  std::vector<const Rule*> out;
  for (const Rule& r : rules)
    if (r.channel == c) out.push_back(&r);
  return out;
}

const Region* RuleSet::region_of(int au) const {
  for (const Region& r : regions)
    if (r.aus.count(au)) return &r;
  return nullptr;
}

void parse_rules_into(RuleSet& set, std::string_view text, const std::string& filename) {
  set.files.push_back(filename);
  RulesParser(set, text, filename).run();
}

void load_rules_into(RuleSet& set, const std::filesystem::path& path) {
  parse_rules_into(set, read_text_file(path), path.string());
}

RuleSet load_rule_set(const std::vector<std::filesystem::path>& extra) {
  RuleSet set;
  load_rules_into(set, data_file("rules/default.rules"));
  for (const auto& p : extra) load_rules_into(set, p);
  return set;
}

}  // namespace mien::anim
