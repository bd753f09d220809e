#include "experiment/spec.h"

#include <stdlib.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "base/read_file.h"
#include "gmock/gmock.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/message.h"
#include "gtest/gtest.h"
#include "plans/parser.h"
#include "tests/common/status_matchers.h"

namespace mural::experiment {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::StartsWith;

class SpecFilesTest : public ::testing::TestWithParam<const char*> {};

TEST_P(SpecFilesTest, EveryPlanHasAValidSpec) {
  absl::StatusOr<Experiment> e = LoadExperiment(GetParam());
  ASSERT_THAT(e, IsOk());
  EXPECT_EQ(e->spec.training_trials(), 1000);  // Table 5.1
  EXPECT_EQ(e->spec.rl_trials(), 2000);        // §5.3
  EXPECT_EQ(e->spec.gridunit(), 1.5);          // Appendix B
}

INSTANTIATE_TEST_SUITE_P(Library, SpecFilesTest,
                         ::testing::Values("plans/experiments/centerpass.textpb",
                                           "plans/experiments/givengo.textpb",
                                           "plans/experiments/singlepass.textpb",
                                           "plans/experiments/uefa_fourwaypass.textpb"));

TEST(SpecTest, SyntaxErrorsNameTheirPlace) {
  EXPECT_THAT(ParseSpec("name: \"x\"\nteam { role: \"A\" pose { x: oops } }\n", "bad.textpb"),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("bad.textpb:2:")));
  // Protobuf's text parser places an unknown field just after its name.
  EXPECT_THAT(ParseSpec("nmae: \"x\"\n", "bad.textpb"),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "bad.textpb:1:5: error: Message type \"mural.v1.ExperimentSpec\" has no "
                       "field named \"nmae\"."));
}

TEST(SpecTest, MeaningErrorsAreAllListed) {
  absl::StatusOr<plans::Plan> plan = plans::ParsePlanFile("plans/library/singlepass.mpl");
  ASSERT_TRUE(plan.ok());
  absl::StatusOr<mural::v1::ExperimentSpec> s = ParseSpec(R"pb(
                                                            team {
                                                              role: "A"
                                                              pose { x: 0 y: 0 }
                                                            }
                                                            team {
                                                              role: "Z"
                                                              pose { x: 90 y: 0 }
                                                            }
                                                            ball_holder: "B"
                                                            opponent_counts: [ 0, 6 ]
                                                            rl_round_size: 0
                                                            gridunit: 0
                                                            generalize_grid: -3
                                                            dribble_end_speed: 1.5
                                                          )pb",
                                                          "s.textpb");
  ASSERT_THAT(s, IsOk());
  EXPECT_THAT(ValidateSpec(*s, *plan, "s.textpb"),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       AllOf(HasSubstr("team role Z is not a role of plan Singlepass"),
                             HasSubstr("role Z starts off the pitch"),
                             HasSubstr("role B of plan Singlepass has no start"),
                             HasSubstr("ball_holder 'B' is not a placed role"),
                             HasSubstr("opponent count 0 is outside 1..5"),
                             HasSubstr("opponent count 6 is outside 1..5"),
                             HasSubstr("no opponent_regions"),
                             HasSubstr("rl_round_size must be at least 1"),
                             HasSubstr("gridunit must be positive"),
                             HasSubstr("generalize_grid must be 0 (off) or a positive number"),
                             HasSubstr("dribble_end_speed must be in 0..1.2 m/cycle"))));
}

TEST(SpecTest, MissingFilesAndPlans) {
  EXPECT_THAT(LoadExperiment("nope.textpb"),
              StatusIs(absl::StatusCode::kNotFound, "nope.textpb: No such file or directory"));
}

// Every double of the spec, found by reflection (so a field added later is covered), set in
// turn to NaN, +inf and -inf in an otherwise valid spec: each is refused by name.
TEST(SpecTest, NonFiniteNumbersAreRefusedNamingTheField) {
  absl::StatusOr<Experiment> e = LoadExperiment("plans/experiments/givengo.textpb");
  ASSERT_THAT(e, IsOk());
  ASSERT_TRUE(ValidateSpec(e->spec, e->plan, "g.textpb").ok());
  using google::protobuf::FieldDescriptor;
  using google::protobuf::Message;
  // (path of a message in the spec, the message) for the spec and every message in it.
  std::vector<std::pair<std::string, Message*>> messages = {{"", &e->spec}};
  int checked = 0;
  for (size_t next = 0; next < messages.size(); ++next) {
    auto [prefix, m] = messages[next];
    const google::protobuf::Descriptor* d = m->GetDescriptor();
    const google::protobuf::Reflection* r = m->GetReflection();
    for (int i = 0; i < d->field_count(); ++i) {
      const FieldDescriptor* f = d->field(i);
      if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
        const int n = f->is_repeated() ? r->FieldSize(*m, f) : 1;
        for (int k = 0; k < n; ++k) {
          Message* sub =
              f->is_repeated() ? r->MutableRepeatedMessage(m, f, k) : r->MutableMessage(m, f);
          std::string at = prefix + f->name();
          if (f->is_repeated()) at += "[" + std::to_string(k) + "]";
          messages.push_back(
              {at + (f->name() == "team" ? " (role " + e->spec.team(k).role() + ") " : "."), sub});
        }
        continue;
      }
      if (f->cpp_type() != FieldDescriptor::CPPTYPE_DOUBLE) continue;
      ASSERT_FALSE(f->is_repeated()) << f->full_name() << ": extend this test";
      const double kept = r->GetDouble(*m, f);
      for (double bad : {std::nan(""), HUGE_VAL, -HUGE_VAL}) {
        r->SetDouble(m, f, bad);
        EXPECT_THAT(ValidateSpec(e->spec, e->plan, "g.textpb"),
                    StatusIs(absl::StatusCode::kInvalidArgument,
                             HasSubstr("g.textpb: error: " + prefix + f->name() +
                                       " is not a finite number")))
            << f->full_name() << " = " << bad;
        ++checked;
      }
      r->SetDouble(m, f, kept);
    }
  }
  // Two team poses (x, y, body), one region (x, y, width, height), gridunit, generalize_grid,
  // dribble_end_speed; three values each.
  EXPECT_EQ(checked, 3 * (2 * 3 + 4 + 1 + 1 + 1));
  EXPECT_TRUE(ValidateSpec(e->spec, e->plan, "g.textpb").ok());
}

TEST(SpecTest, NonFiniteNumbersInSpecTextAreRefused) {
  absl::StatusOr<Experiment> e = LoadExperiment("plans/experiments/givengo.textpb");
  ASSERT_THAT(e, IsOk());
  std::string text = e->spec_text;
  for (auto [from, to] :
       std::vector<std::pair<std::string, std::string>>{{"x: -20 y: -5", "x: nan y: -5"},
                                                        {"width: 14", "width: inf"},
                                                        {"gridunit: 1.5", "gridunit: -infinity"}}) {
    ASSERT_NE(text.find(from), std::string::npos) << from;
    text.replace(text.find(from), from.size(), to);
  }
  EXPECT_THAT(
      ExperimentFromText(text, e->plan_text, "job"),
      StatusIs(absl::StatusCode::kInvalidArgument,
               AllOf(HasSubstr("job (spec): error: team[0] (role A) pose.x is not a finite number"),
                     HasSubstr("job (spec): error: opponent_regions[0].width is not a finite "
                               "number"),
                     HasSubstr("job (spec): error: gridunit is not a finite number"))));
}

// A scratch directory for spec files, removed afterwards.
class SpecFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/mural_spec_test.XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    std::filesystem::create_directories(dir_ + "/specs");
    absl::StatusOr<std::string> spec = ReadSmallFile("plans/experiments/singlepass.textpb");
    ASSERT_THAT(spec, IsOk());
    spec_ = *spec;
    absl::StatusOr<std::string> plan = ReadSmallFile("plans/library/singlepass.mpl");
    ASSERT_THAT(plan, IsOk());
    plan_ = *plan;
  }
  void TearDown() override {
    if (!cwd_.empty()) std::filesystem::current_path(cwd_);
    std::filesystem::remove_all(dir_);
  }
  // The Singlepass spec with `plan_file` in place of its own.
  std::string WriteSpec(const std::string& name, const std::string& plan_file) {
    std::string text = spec_;
    const std::string from = "plan_file: \"../library/singlepass.mpl\"";
    EXPECT_NE(text.find(from), std::string::npos);
    text.replace(text.find(from), from.size(), "plan_file: \"" + plan_file + "\"");
    std::ofstream(dir_ + "/" + name) << text;
    return dir_ + "/" + name;
  }
  void WritePlan(const std::string& name) { std::ofstream(dir_ + "/" + name) << plan_; }
  // Runs the rest of the test from `dir`; TearDown goes back to where the test started.
  void ChangeDirectory(const std::string& dir) {
    if (cwd_.empty()) cwd_ = std::filesystem::current_path();
    std::filesystem::current_path(dir);
  }

  std::string dir_, spec_, plan_;
  std::filesystem::path cwd_;
};

TEST_F(SpecFileTest, PlanFileIsRelativeToTheSpecFilesDirectory) {
  WritePlan("p.mpl");
  const std::string spec = WriteSpec("specs/s.textpb", "../p.mpl");
  absl::StatusOr<Experiment> e = LoadExperiment(spec);  // from the repository root
  ASSERT_THAT(e, IsOk());
  EXPECT_EQ(e->plan.name, "Singlepass");
  EXPECT_EQ(ResolvePlanFile(spec, "../p.mpl"), dir_ + "/specs/../p.mpl");
  // The texts as they were read: what `mural job submit` sends.
  EXPECT_EQ(e->plan_text, plan_);
  EXPECT_EQ(e->spec_text, ReadSmallFile(spec).value());
  // A spec path without a directory: its plan is beside it, in the working directory.
  WritePlan("specs/p.mpl");
  WriteSpec("specs/here.textpb", "p.mpl");
  ChangeDirectory(dir_ + "/specs");
  EXPECT_EQ(ResolvePlanFile("here.textpb", "p.mpl"), "p.mpl");
  e = LoadExperiment("here.textpb");
  ASSERT_THAT(e, IsOk());
}

TEST_F(SpecFileTest, AbsolutePlanFileIsTakenAsItIs) {
  WritePlan("p.mpl");
  EXPECT_EQ(ResolvePlanFile(dir_ + "/specs/s.textpb", dir_ + "/p.mpl"), dir_ + "/p.mpl");
  absl::StatusOr<Experiment> e = LoadExperiment(WriteSpec("specs/s.textpb", dir_ + "/p.mpl"));
  ASSERT_THAT(e, IsOk());
  EXPECT_EQ(e->plan_text, plan_);
}

TEST_F(SpecFileTest, RepositorySpecsLoadFromAnyWorkingDirectory) {
  const std::string root = std::filesystem::current_path();
  ChangeDirectory(dir_);
  for (const char* spec : {"centerpass", "givengo", "singlepass", "uefa_fourwaypass"}) {
    absl::StatusOr<Experiment> e = LoadExperiment(root + "/plans/experiments/" + spec + ".textpb");
    EXPECT_TRUE(e.ok()) << spec << ": " << e.status();
  }
  // And by a relative path from elsewhere in the tree.
  ChangeDirectory(root + "/plans/library");
  EXPECT_TRUE(LoadExperiment("../experiments/givengo.textpb").ok());
}

TEST_F(SpecFileTest, PlanFileErrorsKeepTheirCodeAndNameBothFiles) {
  const std::string missing = WriteSpec("missing.textpb", "nope.mpl");
  EXPECT_THAT(LoadExperiment(missing),
              StatusIs(absl::StatusCode::kNotFound,
                       missing + ": plan_file: " + dir_ + "/nope.mpl: No such file or directory"));
  const std::string dir = WriteSpec("dir.textpb", "specs");
  EXPECT_THAT(LoadExperiment(dir),
              StatusIs(absl::StatusCode::kFailedPrecondition,
                       dir + ": plan_file: " + dir_ + "/specs: is a directory"));
  std::ofstream(dir_ + "/bad.mpl") << "(plam P)";
  EXPECT_THAT(LoadExperiment(WriteSpec("bad.textpb", "bad.mpl")),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       HasSubstr("/bad.mpl:1:2: error: expected 'plan'")));
  EXPECT_THAT(LoadExperiment(WriteSpec("unset.textpb", "")),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("plan_file is not set")));
}

TEST_F(SpecFileTest, SpecsThatAreNotRegularFilesAreRefused) {
  EXPECT_THAT(LoadExperiment(dir_),
              StatusIs(absl::StatusCode::kFailedPrecondition, dir_ + ": is a directory"));
  EXPECT_THAT(LoadExperiment("/dev/zero"),
              StatusIs(absl::StatusCode::kFailedPrecondition, "/dev/zero: not a regular file"));
}

TEST(ParseScaleTest, OneRuleForEveryCommand) {
  for (auto [text, want] : std::vector<std::pair<const char*, double>>{
           {"1", 1}, {"0.01", 0.01}, {"100", 100}, {"2.5e1", 25}, {".5", 0.5}}) {
    absl::StatusOr<double> s = ParseScale(text);
    ASSERT_TRUE(s.ok()) << text << ": " << s.status();
    EXPECT_EQ(*s, want) << text;
  }
  for (const char* text : {"0", "-0", "-1", "100.0001", "1e999", "1e-999", "nan", "-nan", "inf",
                           "-inf", "infinity", "1x", " 1", "1 ", "+1", "0x10", "", "."}) {
    absl::StatusOr<double> s = ParseScale(text);
    EXPECT_THAT(s, StatusIs(absl::StatusCode::kInvalidArgument, "--scale is a number in (0, 100]"))
        << "'" << text << "'" << (s.ok() ? " gave " + std::to_string(*s) : "");
  }
}

// The scale is applied once, where an experiment enters: each trial count times the scale,
// rounded (half away from zero), at least 1, at most INT32_MAX.
TEST(ScaledTest, MultipliesTheTrialCountsOnce) {
  absl::StatusOr<Experiment> e = LoadExperiment("plans/experiments/singlepass.textpb");
  ASSERT_TRUE(e.ok()) << e.status();
  e->spec.set_training_trials(2500);
  e->spec.set_test_trials(25);
  e->spec.set_rl_trials(3);
  absl::StatusOr<Experiment> s = Scaled(*e, 0.1);
  ASSERT_THAT(s.status(), IsOk());
  EXPECT_EQ(s->spec.training_trials(), 250);
  EXPECT_EQ(s->spec.test_trials(), 3);  // 2.5
  EXPECT_EQ(s->spec.rl_trials(), 1);    // 0.3, but a phase runs at least one trial
  EXPECT_EQ(s->scale, 0.1);
  EXPECT_EQ(s->spec_text, e->spec_text);  // the text as given: a job stores the scale beside it
  EXPECT_THAT(Scaled(*s, 0.1), StatusIs(absl::StatusCode::kFailedPrecondition,
                                        "the experiment is already scaled (by 0.1)"));
  e->spec.set_training_trials(2147483647);
  EXPECT_EQ(Scaled(*e, 100)->spec.training_trials(), 2147483647);
  e->spec.set_training_trials(0);
  EXPECT_EQ(Scaled(*e, 1)->spec.training_trials(), 1);
  for (double bad : {0.0, -1.0, 100.5, std::nan(""), HUGE_VAL}) {
    EXPECT_THAT(Scaled(*e, bad), StatusIs(absl::StatusCode::kInvalidArgument,
                                          StartsWith("scale must be in (0, 100], not ")))
        << bad;
  }
}

TEST(ScenarioTest, APureFunctionOfItsCoordinates) {
  absl::StatusOr<Experiment> e = LoadExperiment("plans/experiments/givengo.textpb");
  ASSERT_TRUE(e.ok());
  const Scenario a = MakeScenario(e->spec, ScenarioSet::kTraining, 3, 17);
  const Scenario b = MakeScenario(e->spec, ScenarioSet::kTraining, 3, 17);
  ASSERT_EQ(a.opponents.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a.opponents[i].x, b.opponents[i].x);
    EXPECT_EQ(a.opponents[i].y, b.opponents[i].y);
  }
  EXPECT_EQ(a.seed, b.seed);
  // Another index, set or count gives another scenario.
  EXPECT_NE(MakeScenario(e->spec, ScenarioSet::kTraining, 3, 18).opponents[0].x, a.opponents[0].x);
  EXPECT_NE(MakeScenario(e->spec, ScenarioSet::kTest, 3, 17).opponents[0].x, a.opponents[0].x);
  // Opponents inside their region; the ball at A's feet (0.5 m along its body).
  const mural::v1::Region& g = e->spec.opponent_regions(0);
  for (const Scenario::Placed& o : a.opponents) {
    EXPECT_GE(o.x, g.x());
    EXPECT_LE(o.x, g.x() + g.width());
    EXPECT_GE(o.y, g.y());
    EXPECT_LE(o.y, g.y() + g.height());
  }
  EXPECT_NEAR(a.ball_x, -20 + 0.5 * std::cos(56.3099 * M_PI / 180), 1e-9);
  ASSERT_EQ(a.team.size(), 2u);
  EXPECT_EQ(a.team[1].role, "B");
  EXPECT_EQ(a.team[1].x, -12);
}

}  // namespace
}  // namespace mural::experiment
