// Regression tests for the reliability probe's faults in the animation stage's readers: every
// error names the file (and the line and column where there is one).
#include <gtest/gtest.h>

#include <functional>

#include "anim/expressions.h"
#include "anim/muscles.h"
#include "anim/rules.h"
#include "anim/springs.h"
#include "anim/utterance.h"
#include "core/error.h"
#include "core/testing.h"
#include "scenes/head_generator.h"
#include "core/files.h"

namespace mien::anim {
namespace {

using mien::testing::error_of;

TEST(InputFaults, AnUnsetRuleSettingNamesTheRuleFiles) {
  RuleSet set;
  parse_rules_into(set, "# nothing but a comment\n", "mine.rules");
  EXPECT_EQ(error_of([&] { (void)set.setting("blink_period"); }),
            "mine.rules: setting 'blink_period' is never set (add 'set blink_period VALUE')");
}

TEST(InputFaults, HugeUtteranceTimesAreBlamedOnTheUtterance) {
  EXPECT_EQ(error_of([] { (void)parse_utterance("( hi 0.0 1e9 ) L-L%\n", "long.utt"); }),
            "long.utt:1:10: utterance longer than one hour");
  EXPECT_EQ(error_of([] { (void)parse_utterance("pause comma 0.0 99999\n", "pause.utt"); }),
            "pause.utt:1:17: utterance longer than one hour");
}

TEST(InputFaults, EverySpringValueComesFromTheTable) {
  const std::string shipped = read_text_file(data_file("tables/springs.tsv"));
  const SpringParams p = parse_spring_params(shipped, "springs.tsv");
  EXPECT_FLOAT_EQ(p.k_feedback, 0.5f);  // the table's values, no other default
  EXPECT_FLOAT_EQ(p.momentum, 0.85f);
  for (const std::string key : {"k_feedback", "momentum", "free_rings"}) {
    std::string cut = shipped;
    const size_t at = cut.find("\n" + key + " ");
    ASSERT_NE(at, std::string::npos) << key;
    cut.erase(at + 1, cut.find('\n', at + 1) - at);
    EXPECT_EQ(error_of([&] { (void)parse_spring_params(cut, "springs.tsv"); }), "springs.tsv: '" + key + "' is not given");
  }
}

TEST(InputFaults, SpringValuesOutsideTheirRangeNameKeyLineAndColumn) {
  EXPECT_EQ(error_of([] { (void)parse_spring_params("# springs\nk_bend 1e308\n", "springs.tsv"); }),
            "springs.tsv:2:8: k_bend 1e308 is outside 0..1000");
  EXPECT_EQ(error_of([] { (void)parse_spring_params("momentum    1.5  # too much\n", "springs.tsv"); }),
            "springs.tsv:1:13: momentum 1.5 is outside 0..1");
  EXPECT_EQ(error_of([] { (void)parse_spring_params("k_edge abc\n", "springs.tsv"); }),
            "springs.tsv:1:8: k_edge: 'abc' is not a number");
  EXPECT_EQ(error_of([] { (void)parse_spring_params("k_edge\n", "s.tsv"); }), "s.tsv:1:8: missing k_edge");
  EXPECT_EQ(error_of([] { (void)parse_spring_params("k_edge 1 2\n", "s.tsv"); }), "s.tsv:1:10: unexpected '2'");
  EXPECT_EQ(error_of([] { (void)parse_spring_params("\n  stiffness 1\n", "s.tsv"); }),
            "s.tsv:2:3: unknown key 'stiffness'");
  EXPECT_EQ(error_of([] { (void)parse_spring_params("settle_steps\t1.5\n", "s.tsv"); }),
            "s.tsv:1:14: settle_steps: '1.5' is not an integer");
  EXPECT_EQ(error_of([] { (void)parse_spring_params("momentum 0.5\nmomentum 0.5\n", "s.tsv"); }),
            "s.tsv:2:1: 'momentum' given twice");
}

// The muscle, AU and link tables name the column at fault: a key=value's value (or the number
// inside it), the token of an AU line or a link.
TEST(InputFaults, MuscleTablesNameTheColumn) {
  static const surface::HeadModel head = scenes::generate_head({});
  auto error = [&](const std::string& m, const std::string& a, const std::string& l) {
    return error_of([&] { (void)parse_muscle_system(head, m, a, l, "m.tsv", "a.tsv", "l.tsv"); });
  };
  const std::string ok = "jaw M rotation pivot=@jaw_pivot axis=(1,0,0) angle=20 zone_center=chin zone_radii=(50,50,50)\n";
  EXPECT_EQ(error(ok + "x M linear origin=nowhere insertion=chin angle=30 falloff=5 contraction=1\n", "", ""),
            "m.tsv:2:19: unknown landmark 'nowhere'");
  EXPECT_EQ(error(ok + "x M linear origin=chin+(0,0,q) insertion=chin angle=30 falloff=5 contraction=1\n", "", ""),
            "m.tsv:2:29: origin: 'q' is not a number");
  EXPECT_EQ(error(ok + "x M spiral center=chin\n", "", ""), "m.tsv:2:5: unknown force type 'spiral'");
  EXPECT_EQ(error(ok + "x M sheet origin=chin colour=red\n", "", ""), "m.tsv:2:23: unknown key 'colour'");
  EXPECT_EQ(error(ok + "x LR sheet =chin\n", "", ""), "m.tsv:2:12: expected key=value, got '=chin'");
  EXPECT_EQ(error(ok + "x Q sheet\n", "", ""), "m.tsv:2:3: side must be LR or M, not 'Q'");
  EXPECT_EQ(error(ok + "x M\n", "", ""), "m.tsv:2:5: expected: name side type key=value...");
  // A field that reaches no skin moves nothing: an error at the point that misses, per side.
  const std::string none = ", so it would move nothing: move its points onto the skin or widen its zone";
  EXPECT_EQ(error(ok + "x M point_attraction center=chin+(0,0,200) radius=10 contraction=1\n", "", ""),
            "m.tsv:2:29: this field reaches no skin vertex" + none);
  EXPECT_EQ(error(ok + "x LR linear origin=chin+(0,0,300) insertion=chin+(0,0,290) angle=5 falloff=2 contraction=1\n", "",
                  ""),
            "m.tsv:2:45: this field reaches no skin vertex on side l" + none);
  EXPECT_EQ(error(ok + "x LR sheet origin=chin+(0,0,300) insertion=chin+(0,0,290) width=2 reach=2 contraction=1\n", "", ""),
            "m.tsv:2:44: this field reaches no skin vertex on side l" + none);
  EXPECT_EQ(error(ok, "26 jaw 0.5\n27  nosuchmuscle 1\n", ""), "a.tsv:2:5: unknown muscle 'nosuchmuscle'");
  EXPECT_EQ(error(ok, "99 jaw 0.5\n", ""), "a.tsv:1:1: AU 99 is outside 1..64");
  EXPECT_EQ(error(ok, "26 jaw 1.5\n", ""), "a.tsv:1:8: weight 1.5 is outside 0..1");
  EXPECT_EQ(error(ok, "26 jaw 0.5 extra\n", ""), "a.tsv:1:12: expected: AU muscle weight");
  EXPECT_EQ(error(ok, "", "jaw => jaw 0.5\n"), "l.tsv:1:5: link must be -> or <->, not '=>'");
  EXPECT_EQ(error(ok, "", "jaw -> jaw 0.5\n"), "l.tsv:1:8: a muscle cannot link to itself");
}

TEST(InputFaults, AuTargetRowsNameTheColumn) {
  auto error = [](const std::string& t) { return error_of([&] { (void)parse_au_targets(t, "t.tsv"); }); };
  EXPECT_EQ(error("1+x brow_inner_up 5 10 s\n"), "t.tsv:1:3: '1+x' is not AUs like 1 or 1+2");
  EXPECT_EQ(error("1+99 brow_inner_up 5 10 s\n"), "t.tsv:1:3: AU99 is out of range");
  EXPECT_EQ(error("1 nonsense 5 10 s\n"), "t.tsv:1:3: unknown measure 'nonsense'");
  EXPECT_EQ(error("1 brow_inner_up 5 x s\n"), "t.tsv:1:19: HI: 'x' is not a number");
  EXPECT_EQ(error("1 brow_inner_up 10 5 s\n"), "t.tsv:1:20: the range's low end is above its high end");
  EXPECT_EQ(error("1 brow_inner_up 5 10\n"), "t.tsv:1:22: missing SOURCE (every row needs a source)");
}

}  // namespace
}  // namespace mien::anim
