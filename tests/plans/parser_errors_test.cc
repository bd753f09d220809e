// Malformed MuRAL-PL inputs and the exact FILE:LINE:COL each one reports.
//
// Every expected line and column below was counted by hand from the input text: lines
// and columns are 1-based and columns count bytes. Most inputs are a small valid plan
// (kPlanLines) with one line replaced, so the location is always on a line whose full
// text appears in the test case.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <iterator>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "plans/parser.h"
#include "plans/validate.h"
#include "tests/common/status_matchers.h"

namespace mural::plans {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::ResultOf;
using ::testing::SizeIs;
using ::testing::StartsWith;

// A valid plan with two roles and one case. Column landmarks:
//   line 3: '(' of precondition at 5, of role A at 19, A at 25, its priority at 27,
//           '(' of A's condition at 29, that condition's argument at 39,
//           '(' of role B at 43, '(' of B's condition at 53.
//   line 4: '(' of postcondition at 5.
//   line 6: '(' of the case at 7, plan name at 13, role at 15, step at 17, first field
//           '(' at 19, '(' of the action at 36, its arguments at 47 and 49.
constexpr absl::string_view kPlanLines[] = {
    "(plan P",                                                              // line 1
    "  (step 1",                                                            // line 2
    "    (precondition (role A 1 (has-ball A)) (role B 1 (has-ball A)))",   // line 3
    "    (postcondition (role A 1 (has-ball B)) (role B 1 (has-ball B)))",  // line 4
    "    (application-knowledge",                                           // line 5
    "      (case P A 1 (action-sequence (pass-ball A B))))))",              // line 6
};

std::string ValidPlan() {
  return absl::StrJoin(std::begin(kPlanLines), std::end(kPlanLines), "\n");
}

// kPlanLines with line `line` (1-based) replaced by `text`.
std::string PlanWithLine(int line, absl::string_view text) {
  std::vector<absl::string_view> lines(std::begin(kPlanLines), std::end(kPlanLines));
  lines[line - 1] = text;
  return absl::StrJoin(lines, "\n");
}

// A one-role plan whose single step ends on line 4 at column 44; the plan's ')' is at 45.
constexpr absl::string_view kOneRoleStep1 =
    R"mpl((plan P
  (step 1
    (precondition (role A 1 (has-ball A)))
    (postcondition (role A 1 (has-ball A)))))mpl";

struct ErrorCase {
  std::string name;  // test name suffix
  std::string text;  // the input
  int line;          // expected location of the first error
  int column;
  std::string message;  // a distinctive part of the first error's message
};

// Keeps gtest from dumping the (sometimes 100 kB) input on failure.
void PrintTo(const ErrorCase& c, std::ostream* os) { *os << c.name; }

std::string FirstLine(absl::string_view message) {
  return std::string(message.substr(0, message.find('\n')));
}

std::string Prefix(int line, int column) {
  return absl::StrCat("t.mpl:", line, ":", column, ": error: ");
}

std::string CaseName(const ::testing::TestParamInfo<ErrorCase>& info) { return info.param.name; }

// ---------------------------------------------------------------------------------------
// Pass 1: shape (lexer and syntax reader). These fail in ReadPlanSyntax already, with a
// single error.

// One row per case, with its line and column kept together.
// clang-format off
std::vector<ErrorCase> SyntaxCases() {
  return {
      // --- Start and end of input.
      {"EmptyInput", "", 1, 1, "expected '(' to start the plan, found end of input"},
      {"CommentOnly", "; nothing but a comment\n", 2, 1,
       "expected '(' to start the plan, found end of input"},
      {"CloseParenFirst", ")", 1, 1, "expected '(' to start the plan, found ')'"},
      {"TextBeforePlan", "hello\n(plan P)", 1, 1,
       "expected '(' to start the plan, found 'hello'"},
      {"TextAfterPlan", ValidPlan() + "\nextra", 7, 1,
       "expected end of input after the plan, found 'extra'"},
      // Line 6 of the valid plan closes the plan at column 55.
      {"ExtraCloseParenAfterPlan", ValidPlan() + ")", 6, 56,
       "expected end of input after the plan, found ')'"},
      // The plan's final ')' removed: end of input is just after line 6's column 54. At
      // end of input the error names the innermost unclosed '(' and where it opened.
      {"MissingCloseParenAtEnd", ValidPlan().substr(0, ValidPlan().size() - 1), 6, 55,
       "expected ')' to close (plan ...) opened at 1:1, found end of input"},
      {"MissingCloseParenInStep", "(plan P\n  (step 1", 2, 10,
       "expected ')' to close (step ...) opened at 2:3, found end of input"},
      // Cut inside a role: line 3 is 40 bytes long.
      {"MissingCloseParenInRole",
       "(plan P\n  (step 1\n    (precondition (role A 1 (has-ball A)", 3, 41,
       "expected ')' to close (role ...) opened at 3:19, found end of input"},
      {"DeeplyNested", std::string(100000, '('), 1, 2, "expected 'plan', found '('"},
      {"DeeplyNestedInsidePlan", "(plan P " + std::string(100000, '('), 1, 10,
       "expected success, failure, rotation-limit or step in plan, found '('"},

      // --- Lexer: characters, numbers, token length.
      {"HashCharacter",
       PlanWithLine(3, "    (precondition # (role A 1 (has-ball A)) (role B 1 (has-ball A)))"),
       3, 19, "unexpected character '#'"},
      {"HashInsideSymbol",
       PlanWithLine(3,
                    "    (precondition (role A 1 (has-ball A#)) (role B 1 (has-ball A)))"),
       3, 40, "unexpected character '#' in symbol"},
      {"NonAsciiByte",
       PlanWithLine(3, "    (precondition (role \xc3\xa9 1 (has-ball A)) (role B 1 (has-ball A)))"),
       3, 25, "unexpected character byte 0xc3"},
      {"NonAsciiByteInsideSymbol",
       PlanWithLine(
           3, "    (precondition (role A 1 (has-ball A\xc3\xa9)) (role B 1 (has-ball A)))"),
       3, 40, "unexpected character byte 0xc3 in symbol"},
      {"LoneMinus", "(plan P\n  (step -)", 2, 9, "unexpected character '-'"},
      {"NumberWithTwoDots", "(plan P\n  (step 1.2.3))", 2, 9, "malformed number '1.2.3'"},
      {"NumberWithInnerMinus", "(plan P (success 7-2))", 1, 18, "malformed number '7-2'"},
      // 1e999 does not fit a double.
      {"NumberOutOfRange", "(plan P\n  (rotation-limit 1e999 15))", 2, 19,
       "number '1e999' is out of range"},
      // from_chars does parse "-inf"; the lexer's finiteness check refuses it.
      {"NegativeInfinity", "(plan P (rotation-limit -inf 15))", 1, 25,
       "malformed number '-inf'"},
      // Non-finite numbers are never numbers: "nan" and "inf" lex as symbols, which no
      // numeric field takes; with a sign they are malformed numbers or a bad character.
      {"NanIsNotANumber", "(plan P (rotation-limit nan 15))", 1, 25,
       "expected a max-rotation in degrees, found 'nan'"},
      {"InfinityIsNotANumber", "(plan P (rotation-limit 90 inf))", 1, 28,
       "expected a rotation-increment in degrees, found 'inf'"},
      {"NegativeNan", "(plan P (rotation-limit -nan 15))", 1, 25, "malformed number '-nan'"},
      {"NegativeInfinitySpelledOut", "(plan P (rotation-limit -infinity 15))", 1, 25,
       "malformed number '-infinity'"},
      {"PlusInfinity", "(plan P (rotation-limit +inf 15))", 1, 25, "unexpected character '+'"},
      {"NanGridUnit",
       PlanWithLine(6, "      (case P A 1 (grid-unit nan) (action-sequence (pass-ball A B))))))"),
       6, 30, "expected a grid unit, found 'nan'"},
      {"InfiniteRotation",
       PlanWithLine(6, "      (case P A 1 (rotation inf) (action-sequence (pass-ball A B))))))"),
       6, 29, "expected a rotation in degrees, found 'inf'"},
      {"TokenTooLong", "(plan " + std::string(129, 'A') + ")", 1, 7,
       "token longer than 128 bytes"},
      // A tab is one byte, hence one column.
      {"TabIsOneColumn", "(plan P\n\t(stepx 1))", 2, 2, "unknown section 'stepx' in plan"},

      // --- The plan.
      {"WrongKeyword", "(plam P)", 1, 2, "expected 'plan', found 'plam'"},
      {"MissingPlanName", "(plan\n  (step 1))", 2, 3, "expected a plan name, found '('"},
      {"UnknownPlanSection", "(plan P\n  (steps 1))", 2, 3,
       "unknown section 'steps' in plan (expected success, failure, rotation-limit or "
       "step)"},
      {"DuplicatePlanSuccess", "(plan P (success 1) (success 2))", 1, 21,
       "duplicate (success ...) in plan"},
      {"NonIntegerPlanCount", "(plan P (failure 2.5))", 1, 18,
       "expected an integer failure count, found 2.5"},

      // --- Steps.
      {"StepNumberNotANumber", "(plan P\n  (step one))", 2, 9,
       "expected a step number, found 'one'"},
      {"StepNumberTooLarge", "(plan P\n  (step 3000000000))", 2, 9,
       "expected a step number, found 3000000000"},
      {"UnknownStepSection", "(plan P\n  (step 1\n    (pre (role A 1 (has-ball A)))))", 3,
       5, "unknown section 'pre' in step 1"},
      {"DuplicatePrecondition",
       R"mpl((plan P
  (step 1
    (precondition (role A 1 (has-ball A)))
    (precondition (role A 1 (has-ball A)))))
)mpl",
       4, 5, "duplicate (precondition ...) in step 1"},
      // Reported at the step's ')', where the postcondition was due.
      {"MissingPostcondition",
       R"mpl((plan P
  (step 1
    (precondition (role A 1 (has-ball A)))))
)mpl",
       3, 43, "expected (postcondition ...) in step 1"},
      {"MissingPrecondition", "(plan P\n  (step 1))", 2, 10,
       "expected (precondition ...) in step 1"},
      // Reported at the goto step's '('.
      {"GotoStepWithPrecondition",
       std::string(kOneRoleStep1) +
           "\n  (step 2 (goto 1) (precondition (role A 1 (has-ball A)))))",
       5, 3, "step 2: a (goto ...) step has no conditions or cases"},
      {"DuplicateGoto", "(plan P\n  (step 2 (goto 1) (goto 1)))", 2, 20,
       "duplicate (goto ...) in step 2"},
      {"NonIntegerGoto", "(plan P\n  (step 2 (goto 1.5)))", 2, 17,
       "expected a step number to go to, found 1.5"},

      // --- Condition sets, roles and conditions (line 3 of kPlanLines replaced).
      {"DuplicateTimeout",
       PlanWithLine(3,
                    "    (precondition (timeout 5) (timeout 6) (role A 1 (has-ball A)) "
                    "(role B 1 (has-ball A)))"),
       3, 31, "duplicate (timeout ...) in precondition"},
      {"NonIntegerTimeout",
       PlanWithLine(3,
                    "    (precondition (timeout 1.5) (role A 1 (has-ball A)) "
                    "(role B 1 (has-ball A)))"),
       3, 28, "expected an integer timeout in cycles, found 1.5"},
      {"UnknownConditionSetSection",
       PlanWithLine(3, "    (precondition (rol A 1 (has-ball A)) (role B 1 (has-ball A)))"),
       3, 19, "unknown section 'rol' in precondition (expected timeout or role)"},
      {"RoleNameIsANumber",
       PlanWithLine(3, "    (precondition (role 7 1 (has-ball A)) (role B 1 (has-ball A)))"),
       3, 25, "expected a role name, found number 7"},
      {"RolePriorityNotAnInteger",
       PlanWithLine(3,
                    "    (precondition (role A 0.5 (has-ball A)) (role B 1 (has-ball A)))"),
       3, 27, "expected an integer role priority, found 0.5"},
      {"RolePriorityASymbol",
       PlanWithLine(3,
                    "    (precondition (role A high (has-ball A)) (role B 1 (has-ball A)))"),
       3, 27, "expected an integer role priority, found 'high'"},
      {"ConditionWithoutParens",
       PlanWithLine(3, "    (precondition (role A 1 has-ball A) (role B 1 (has-ball A)))"),
       3, 29, "expected '(' to start a condition, found 'has-ball'"},
      {"NestedListAsArgument",
       PlanWithLine(3,
                    "    (precondition (role A 1 (has-ball (A))) (role B 1 (has-ball A)))"),
       3, 39, "expected a symbol, a number or ')' in (has-ball ...), found '('"},

      // --- Application knowledge and cases (line 6 of kPlanLines replaced).
      {"UnknownKnowledgeSection",
       PlanWithLine(6, "      (cases P A 1 (action-sequence (pass-ball A B))))))"), 6, 7,
       "unknown section 'cases' in application-knowledge (expected case)"},
      {"CaseStepNotANumber",
       PlanWithLine(6, "      (case P A x (action-sequence (pass-ball A B))))))"), 6, 17,
       "expected the case's step number, found 'x'"},
      {"UnknownCaseField",
       PlanWithLine(6, "      (case P A 1 (grid 1.5) (action-sequence (pass-ball A B))))))"),
       6, 19, "unknown section 'grid' in case"},
      {"DuplicateCaseField",
       PlanWithLine(
           6, "      (case P A 1 (success 1) (success 2) (action-sequence (pass-ball A B))))))"),
       6, 31, "duplicate (success ...) in case"},
      // Reported at the case's ')'.
      {"MissingActionSequence", PlanWithLine(6, "      (case P A 1 (success 1)))))"), 6, 30,
       "expected (action-sequence ...) in case"},
      {"ActionWithoutParens",
       PlanWithLine(6, "      (case P A 1 (action-sequence pass-ball))))))"), 6, 36,
       "expected '(' to start an action, found 'pass-ball'"},
      {"NonIntegerGridCell",
       PlanWithLine(6,
                    "      (case P A 1 (opponent-constellation (7.5 2)) "
                    "(action-sequence (pass-ball A B))))))"),
       6, 44, "expected an integer grid x, found 7.5"},
  };
}
// clang-format on

class SyntaxErrorTest : public ::testing::TestWithParam<ErrorCase> {};

TEST_P(SyntaxErrorTest, ReportsFirstErrorLocation) {
  const ErrorCase& c = GetParam();
  absl::StatusOr<Plan> plan = ParsePlan(c.text, "t.mpl");
  // The syntax pass stops at its first error: one line, and the same from
  // ReadPlanSyntax alone.
  ASSERT_THAT(plan, StatusIs(absl::StatusCode::kInvalidArgument,
                             AllOf(StartsWith(Prefix(c.line, c.column)), HasSubstr(c.message),
                                   Not(HasSubstr("\n")))));
  absl::StatusOr<Plan> syntax = ReadPlanSyntax(c.text, "t.mpl");
  ASSERT_THAT(syntax, Not(IsOk()));
  EXPECT_EQ(syntax.status(), plan.status());
}

INSTANTIATE_TEST_SUITE_P(Syntax, SyntaxErrorTest, ::testing::ValuesIn(SyntaxCases()), CaseName);

// ---------------------------------------------------------------------------------------
// Pass 2: meaning (validator). These read fine and fail in ValidatePlan.

// One row per case, with its line and column kept together.
// clang-format off
std::vector<ErrorCase> ValidationCases() {
  return {
      // --- Conditions (line 3 of kPlanLines replaced; A's condition '(' is at 29).
      {"UnknownCondition",
       PlanWithLine(3, "    (precondition (role A 1 (has-bal A)) (role B 1 (has-ball A)))"),
       3, 29, "unknown condition 'has-bal' (expected one of has-ball, "},
      {"UnknownNegatedCondition",
       PlanWithLine(3,
                    "    (precondition (role A 1 (not owns-ball A)) (role B 1 (has-ball A)))"),
       3, 29, "unknown condition 'owns-ball'"},
      {"HasBallTwoArguments",
       PlanWithLine(3, "    (precondition (role A 1 (has-ball A B)) (role B 1 (has-ball A)))"),
       3, 29, "(has-ball ...) takes a role, found 2 arguments"},
      {"HasBallNoArguments",
       PlanWithLine(3, "    (precondition (role A 1 (has-ball)) (role B 1 (has-ball A)))"), 3,
       29, "(has-ball ...) needs a role name as argument 1"},
      {"NumberWhereRoleExpected",
       PlanWithLine(3, "    (precondition (role A 1 (has-ball 5)) (role B 1 (has-ball A)))"),
       3, 39, "(has-ball ...) needs a role name as argument 1"},
      {"ConditionRoleNotInStep",
       PlanWithLine(3, "    (precondition (role A 1 (has-ball C)) (role B 1 (has-ball A)))"),
       3, 39, "role C is not a role of this step (roles: A B)"},
      {"RectangleWithFiveNumbers",
       PlanWithLine(3,
                    "    (precondition (role A 1 (in-rectangle-rel A 1 2 3 4 5)) "
                    "(role B 1 (has-ball A)))"),
       3, 29,
       "(in-rectangle-rel ...) takes a role and 8 corner coordinates or x y width height, "
       "found 6 arguments"},
      // (in-rectangle-rel A x y width height): A at 47, x 49, y 51, width 53, height 55.
      {"RectangleZeroWidth",
       PlanWithLine(3,
                    "    (precondition (role A 1 (in-rectangle-rel A 1 2 0 3)) "
                    "(role B 1 (has-ball A)))"),
       3, 53, "a rectangle's width must be positive, found 0"},
      // A bad height is reported at the height token.
      {"RectangleZeroHeight",
       PlanWithLine(3,
                    "    (precondition (role A 1 (in-rectangle-rel A 1 2 3 0)) "
                    "(role B 1 (has-ball A)))"),
       3, 55, "a rectangle's height must be positive, found 0"},
      {"UniformNumberTwelve",
       PlanWithLine(3,
                    "    (precondition (role A 1 (uniform-no A 12)) (role B 1 (has-ball A)))"),
       3, 43, "a uniform number is an integer from 1 to 11"},
      {"PlayModeIsANumber",
       PlanWithLine(3, "    (precondition (role A 1 (play-mode A 3)) (role B 1 (has-ball A)))"),
       3, 42, "a play mode is a symbol such as play_on"},

      // --- Condition sets. A condition set has one location, its '(', so a bad timeout
      // is reported there and not at the timeout's number.
      {"NegativeTimeout",
       PlanWithLine(3,
                    "    (precondition (timeout -5) (role A 1 (has-ball A)) "
                    "(role B 1 (has-ball A)))"),
       3, 5, "timeout must be non-negative, found -5"},
      {"SameRoleTwiceInPrecondition",
       PlanWithLine(3, "    (precondition (role A 1 (has-ball A)) (role A 1 (has-ball A)))"),
       3, 43, "role A appears twice in the precondition"},
      {"EmptyPrecondition", PlanWithLine(3, "    (precondition)"), 3, 5,
       "the precondition names no role"},
      {"RoleMissingFromPostcondition",
       PlanWithLine(4, "    (postcondition (role A 1 (has-ball B)))"), 4, 5,
       "role B is in the precondition but not in the postcondition"},
      {"RoleOnlyInPostcondition",
       PlanWithLine(4,
                    "    (postcondition (role A 1 (has-ball B)) (role B 1 (has-ball B)) "
                    "(role C 1 (has-ball B)))"),
       4, 5, "role C is in the postcondition but not in the precondition"},

      // --- Cases and actions (line 6 of kPlanLines replaced; the case's '(' is at 7,
      // the action's '(' at 36 and its arguments at 47 and 49).
      {"CasePlanDiffers",
       PlanWithLine(6, "      (case Q A 1 (action-sequence (pass-ball A B))))))"), 6, 7,
       "case names plan Q but sits in plan P"},
      {"CaseStepDiffers",
       PlanWithLine(6, "      (case P A 2 (action-sequence (pass-ball A B))))))"), 6, 7,
       "case names step 2 but sits in step 1"},
      {"CaseRoleNotInStep",
       PlanWithLine(6, "      (case P C 1 (action-sequence (goto-ball C))))))"), 6, 7,
       "case names role C, which step 1 does not have"},
      {"NegativeCaseSuccess",
       PlanWithLine(6, "      (case P A 1 (success -1) (action-sequence (pass-ball A B))))))"),
       6, 7, "success count is negative"},
      {"GridunitZero",
       PlanWithLine(6, "      (case P A 1 (gridunit 0) (action-sequence (pass-ball A B))))))"),
       6, 7, "gridunit must be positive, found 0"},
      {"EmptyActionSequence", PlanWithLine(6, "      (case P A 1 (action-sequence)))))"), 6,
       7, "the action-sequence is empty"},
      {"UnknownAction",
       PlanWithLine(6, "      (case P A 1 (action-sequence (pass A B))))))"), 6, 36,
       "unknown action 'pass' (expected one of goto-area-rel, "},
      {"ActionOfAnotherRole",
       PlanWithLine(6, "      (case P A 1 (action-sequence (pass-ball B A))))))"), 6, 47,
       "an action of role A's case must be A's own, found B"},
      {"PassBallToItself",
       PlanWithLine(6, "      (case P A 1 (action-sequence (pass-ball A A))))))"), 6, 49,
       "a player cannot pass to itself"},
      {"ActionRoleIsANumber",
       PlanWithLine(6, "      (case P A 1 (action-sequence (goto-ball 3))))))"), 6, 47,
       "(goto-ball ...) needs a role name as argument 1"},
      {"ScanFieldBadFlag",
       PlanWithLine(6, "      (case P A 1 (action-sequence (scan-field A body))))))"), 6, 50,
       "expected use_body or no_use_body"},
      {"DribbleOddCoordinates",
       PlanWithLine(6, "      (case P A 1 (action-sequence (dribble-ball-rel A 1 2 3))))))"),
       6, 36,
       "(dribble-ball-rel ...) takes a role and x y pairs of waypoints, found 4 arguments"},
      {"SymbolWhereNumberExpected",
       PlanWithLine(6, "      (case P A 1 (action-sequence (goto-position-rel A x 2))))))"),
       6, 57, "(goto-position-rel ...) expects numbers, found 'x'"},
      {"NanWhereNumberExpected",
       PlanWithLine(6, "      (case P A 1 (action-sequence (goto-position-rel A nan 2))))))"),
       6, 57, "(goto-position-rel ...) expects numbers, found 'nan'"},
      // (in-rectangle-rel A x y width height): x at 49.
      {"InfiniteRectangle",
       PlanWithLine(3,
                    "    (precondition (role A 1 (in-rectangle-rel A inf 2 3 4)) "
                    "(role B 1 (has-ball A)))"),
       3, 49, "(in-rectangle-rel ...) expects numbers, found 'inf'"},

      // --- Plan level. RotationLimit and the plan's counts carry no location of their
      // own, so these are reported at the plan's '(' (1:1).
      {"RotationLimitMaxTooLarge",
       R"mpl((plan P
  (rotation-limit 200 15)
  (step 1
    (precondition (role A 1 (has-ball A)))
    (postcondition (role A 1 (has-ball A)))))
)mpl",
       1, 1, "rotation-limit max-rotation 200 is outside [0, 180]"},
      {"RotationLimitZeroIncrement",
       R"mpl((plan P
  (rotation-limit 120 0)
  (step 1
    (precondition (role A 1 (has-ball A)))
    (postcondition (role A 1 (has-ball A)))))
)mpl",
       1, 1, "rotation-limit rotation-increment must be positive when max-rotation is"},
      {"RotationIncrementTooLarge",
       R"mpl((plan P
  (rotation-limit 120 95)
  (step 1
    (precondition (role A 1 (has-ball A)))
    (postcondition (role A 1 (has-ball A)))))
)mpl",
       1, 1, "rotation-limit rotation-increment 95 is outside [0, 90]"},
      {"NegativePlanFailure",
       R"mpl((plan P (failure -3)
  (step 1
    (precondition (role A 1 (has-ball A)))
    (postcondition (role A 1 (has-ball A)))))
)mpl",
       1, 1, "plan failure count is negative"},
      {"NoSteps", "(plan P)", 1, 1, "the plan has no steps"},

      // --- Step numbers and gotos: reported at the step's '('.
      {"NegativeStepNumber",
       R"mpl((plan P
  (step -1
    (precondition (role A 1 (has-ball A)))
    (postcondition (role A 1 (has-ball A)))))
)mpl",
       2, 3, "step numbers must be non-negative"},
      {"DuplicateStepNumbers",
       R"mpl((plan P
  (step 1
    (precondition (role A 1 (has-ball A)))
    (postcondition (role A 1 (has-ball A))))
  (step 1
    (precondition (role A 1 (has-ball A)))
    (postcondition (role A 1 (has-ball A)))))
)mpl",
       5, 3, "step number 1 is used twice"},
      {"GotoMissingStep", std::string(kOneRoleStep1) + "\n  (step 2 (goto 9)))", 5, 3,
       "goto names step 9, which the plan does not have"},
      {"GotoItself", std::string(kOneRoleStep1) + "\n  (step 2 (goto 2)))", 5, 3,
       "a step cannot go to itself"},
  };
}
// clang-format on

class ValidationErrorTest : public ::testing::TestWithParam<ErrorCase> {};

TEST_P(ValidationErrorTest, ReportsFirstErrorLocation) {
  const ErrorCase& c = GetParam();
  // The shape is fine: the error must come from the meaning pass.
  absl::StatusOr<Plan> syntax = ReadPlanSyntax(c.text, "t.mpl");
  ASSERT_THAT(syntax, IsOk());
  absl::StatusOr<Plan> plan = ParsePlan(c.text, "t.mpl");
  ASSERT_THAT(plan, StatusIs(absl::StatusCode::kInvalidArgument,
                             ResultOf(FirstLine, AllOf(StartsWith(Prefix(c.line, c.column)),
                                                       HasSubstr(c.message)))));
  // ValidatePlan on the read model says the same.
  EXPECT_EQ(ValidatePlan(*syntax, "t.mpl"), plan.status());
}

INSTANTIATE_TEST_SUITE_P(Validation, ValidationErrorTest, ::testing::ValuesIn(ValidationCases()),
                         CaseName);

// ---------------------------------------------------------------------------------------
// Whole-input properties.

TEST(ParserErrorsTest, BaseInputsAreValid) {
  // Each case above differs from these in one place, so its error is the one intended.
  absl::StatusOr<Plan> plan = ParsePlan(ValidPlan(), "t.mpl");
  ASSERT_THAT(plan, IsOk());
  EXPECT_EQ(plan->CaseCount(), 1u);
  absl::StatusOr<Plan> one_role = ParsePlan(std::string(kOneRoleStep1) + ")", "t.mpl");
  EXPECT_THAT(one_role, IsOk());
  // A token of exactly the maximum length is fine (only 129 bytes is too long).
  const std::string name(128, 'A');
  absl::StatusOr<Plan> long_name = ReadPlanSyntax(absl::StrCat("(plan ", name, ")"), "t.mpl");
  ASSERT_THAT(long_name, IsOk());
  EXPECT_EQ(long_name->name, name);
}

// Parses "t.mpl:LINE:COL: error: ..." into {LINE, COL}; {0, 0} if it is not that.
std::pair<int, int> LocationOf(absl::string_view error_line) {
  std::vector<absl::string_view> parts = absl::StrSplit(error_line, absl::MaxSplits(':', 3));
  std::pair<int, int> loc{0, 0};
  if (parts.size() < 4 || parts[0] != "t.mpl" || !absl::SimpleAtoi(parts[1], &loc.first) ||
      !absl::SimpleAtoi(parts[2], &loc.second)) {
    return {0, 0};
  }
  return loc;
}

TEST(ParserErrorsTest, ReportsEverySemanticErrorOnePerLineInFileOrder) {
  // Four independent problems: an unknown role and an unknown condition on line 3, a bad
  // grid unit and a pass to itself on line 6.
  const std::string text = absl::StrJoin(
      {
          "(plan P",
          "  (step 1",
          "    (precondition (role A 1 (has-ball C)) (role B 1 (has-bal A)))",
          "    (postcondition (role A 1 (has-ball B)) (role B 1 (has-ball B)))",
          "    (application-knowledge",
          "      (case P A 1 (gridunit 0) (action-sequence (pass-ball A A))))))",
      },
      "\n");
  // File order holds for this layout only: the validator does not sort, and it reports
  // plan-level and step-number errors before the errors inside earlier steps.
  ASSERT_TRUE(ReadPlanSyntax(text, "t.mpl").ok());
  absl::StatusOr<Plan> plan = ParsePlan(text, "t.mpl");
  ASSERT_THAT(plan, StatusIs(absl::StatusCode::kInvalidArgument));
  const std::vector<std::string> lines = absl::StrSplit(plan.status().message(), '\n');
  ASSERT_THAT(lines, SizeIs(4)) << plan.status().message();
  EXPECT_EQ(lines[0], Prefix(3, 39) + "role C is not a role of this step (roles: A B)");
  EXPECT_THAT(lines[1], StartsWith(Prefix(3, 53) + "unknown condition 'has-bal'"));
  EXPECT_EQ(lines[2], Prefix(6, 7) + "gridunit must be positive, found 0");
  EXPECT_EQ(lines[3], Prefix(6, 62) + "a player cannot pass to itself");

  std::vector<std::pair<int, int>> locations;
  for (const std::string& line : lines) {
    locations.push_back(LocationOf(line));
    EXPECT_NE(locations.back(), std::make_pair(0, 0)) << line;
  }
  EXPECT_TRUE(std::is_sorted(locations.begin(), locations.end()));
}

TEST(ParserErrorsTest, CapsTheNumberOfReportedErrors) {
  // Role A has 25 unknown conditions, all on line 3.
  std::string conditions;
  for (int i = 0; i < 25; ++i) absl::StrAppend(&conditions, " (nope A)");
  const std::string text = PlanWithLine(
      3, absl::StrCat("    (precondition (role A 1", conditions, ") (role B 1 (has-ball A)))"));
  absl::StatusOr<Plan> plan = ParsePlan(text, "t.mpl");
  ASSERT_THAT(plan, StatusIs(absl::StatusCode::kInvalidArgument));
  const std::vector<std::string> lines = absl::StrSplit(plan.status().message(), '\n');
  ASSERT_THAT(lines, SizeIs(kMaxReportedErrors + 1));
  // " (nope A)" is 9 bytes; the first starts at column 29.
  EXPECT_THAT(lines[0], StartsWith(Prefix(3, 29) + "unknown condition 'nope'"));
  EXPECT_THAT(lines[1], StartsWith(Prefix(3, 38) + "unknown condition 'nope'"));
  EXPECT_EQ(lines.back(), "... and 5 more errors");
}

// The grammar has a fixed depth, so nesting fails at the first '(' it does not expect,
// without recursing into the rest (the fuzzer's -timeout guards the time).
TEST(ParserErrorsTest, DeepNestingFailsAtTheFirstUnexpectedParen) {
  absl::StatusOr<Plan> plan = ParsePlan(std::string(100000, '('), "t.mpl");
  EXPECT_THAT(plan, StatusIs(absl::StatusCode::kInvalidArgument, StartsWith(Prefix(1, 2))));
  // Inside a condition, arguments are atoms: the nested '(' at column 43 is refused.
  plan = ParsePlan(
      "(plan P (step 1 (precondition (role A -1 (" + std::string(100000, '(') + "has-ball A))))",
      "t.mpl");
  EXPECT_THAT(plan, StatusIs(absl::StatusCode::kInvalidArgument,
                             StartsWith(Prefix(1, 43) + "expected a condition name, found '('")));
}

TEST(ParserErrorsTest, InputOverMaxBytesIsResourceExhausted) {
  const std::string text = ValidPlan();
  ParseOptions options;
  options.max_bytes = 16;
  EXPECT_THAT(
      ParsePlan(text, "t.mpl", options),
      StatusIs(absl::StatusCode::kResourceExhausted,
               AllOf(StartsWith("t.mpl: error: "), HasSubstr("more than the limit of 16"))));
  EXPECT_THAT(
      ReadPlanSyntax(text, "t.mpl", options),
      StatusIs(absl::StatusCode::kResourceExhausted, HasSubstr("more than the limit of 16")));
  // Exactly at the limit is fine.
  options.max_bytes = text.size();
  EXPECT_THAT(ParsePlan(text, "t.mpl", options), IsOk());
}

TEST(ParserErrorsTest, MissingFileIsNotFound) {
  const std::string path = ::testing::TempDir() + "/parser_errors_test_no_such_plan.mpl";
  std::remove(path.c_str());
  EXPECT_THAT(ParsePlanFile(path), StatusIs(absl::StatusCode::kNotFound, HasSubstr(path)));
}

// What cannot be read whole is refused before any parsing, without blocking on a FIFO: the
// errors of base/read_file.h, none of them kInvalidArgument (that code is for a bad plan).
TEST(ParserErrorsTest, DirectoriesFifosAndDevicesAreRefused) {
  const std::string dir = ::testing::TempDir() + "/parser_errors_test_dir";
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(std::filesystem::create_directories(dir));
  absl::StatusOr<Plan> plan = ParsePlanFile(dir);
  EXPECT_THAT(plan, StatusIs(absl::StatusCode::kFailedPrecondition, dir + ": is a directory"));

  const std::string fifo = dir + "/fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // The read runs on a thread: were it to block, a writer opened after 5 s releases it.
  std::future<absl::StatusOr<Plan>> read =
      std::async(std::launch::async, [&] { return ParsePlanFile(fifo); });
  if (read.wait_for(std::chrono::seconds(5)) != std::future_status::ready) {
    ADD_FAILURE() << "ParsePlanFile blocked on a FIFO";
    ::close(::open(fifo.c_str(), O_WRONLY | O_NONBLOCK));
  }
  plan = read.get();
  EXPECT_THAT(plan, StatusIs(absl::StatusCode::kFailedPrecondition, fifo + ": not a regular file"));

  plan = ParsePlanFile("/dev/zero");
  EXPECT_THAT(plan,
              StatusIs(absl::StatusCode::kFailedPrecondition, "/dev/zero: not a regular file"));
  std::filesystem::remove_all(dir);
}

TEST(ParserErrorsTest, FileErrorsNameThePathAndRespectMaxBytes) {
  const std::string path = ::testing::TempDir() + "/parser_errors_test_bad_plan.mpl";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << "; a plan with a typo\n(plam P)\n";
  }
  EXPECT_THAT(
      ParsePlanFile(path),
      StatusIs(absl::StatusCode::kInvalidArgument,
               StartsWith(absl::StrCat(path, ":2:2: error: expected 'plan', found 'plam'"))));

  ParseOptions options;
  options.max_bytes = 8;
  EXPECT_THAT(ParsePlanFile(path, options),
              StatusIs(absl::StatusCode::kResourceExhausted, HasSubstr(path)));

  std::remove(path.c_str());
}

}  // namespace
}  // namespace mural::plans
