#include "plans/printer.h"

#include <openssl/evp.h>

#include <charconv>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

namespace mural::plans {
namespace {

class Writer {
 public:
  explicit Writer(std::string* out) : out_(out) {}

  void Line(int depth, absl::string_view text) {
    out_->append(static_cast<size_t>(2 * depth), ' ');
    out_->append(text.data(), text.size());
    out_->push_back('\n');
  }
  void Close(int depth, absl::string_view what) {
    out_->append(static_cast<size_t>(2 * depth), ' ');
    out_->append(") ;; end ");
    out_->append(what.data(), what.size());
    out_->push_back('\n');
  }
  void Indent(int depth) { out_->append(static_cast<size_t>(2 * depth), ' '); }
  void Text(absl::string_view text) { out_->append(text.data(), text.size()); }
  void Number(double v) { AppendNumber(v, out_); }
  void Int(int64_t v) { absl::StrAppend(out_, v); }
  void Newline() { out_->push_back('\n'); }

  void Args(const std::vector<Arg>& args) { AppendArgs(args, out_); }

  void CountLine(int depth, absl::string_view keyword, int64_t v) {
    Indent(depth);
    Text("(");
    Text(keyword);
    Text(" ");
    Int(v);
    Text(")\n");
  }

  void ConditionSetBlock(int depth, absl::string_view which, const ConditionSet& set) {
    Line(depth, absl::StrCat("(", which));
    CountLine(depth + 1, "timeout", set.timeout);
    for (const RolePerspective& role : set.roles) {
      Indent(depth + 1);
      Text("(role ");
      Text(role.role);
      Text(" ");
      Int(role.priority);
      if (role.conditions.empty()) {
        Text(")\n");
        continue;
      }
      Newline();
      for (const Condition& c : role.conditions) {
        Indent(depth + 2);
        Text(c.negated ? "(not " : "(");
        Text(c.name);
        Args(c.args);
        Text(")\n");
      }
      Close(depth + 1, absl::StrCat("role ", role.role));
    }
    Close(depth, which);
  }

  void CaseBlock(int depth, const Case& c) {
    Indent(depth);
    Text("(case ");
    Text(c.plan);
    Text(" ");
    Text(c.role);
    Text(" ");
    Int(c.step);
    Newline();
    Indent(depth + 1);
    Text("(gridunit ");
    Number(c.gridunit);
    Text(")\n");
    CountLine(depth + 1, "success", c.success);
    CountLine(depth + 1, "failure", c.failure);
    Indent(depth + 1);
    Text("(rotation ");
    Number(c.rotation);
    Text(")\n");
    Indent(depth + 1);
    Text("(opponent-constellation");
    for (const GridCell& cell : c.opponent_constellation) {
      Text(" (");
      Int(cell.x);
      Text(" ");
      Int(cell.y);
      Text(")");
    }
    Text(")\n");
    Line(depth + 1, "(action-sequence");
    for (const Action& a : c.action_sequence) {
      Indent(depth + 2);
      Text("(");
      Text(a.name);
      Args(a.args);
      Text(")\n");
    }
    Close(depth + 1, "action-sequence");
    Close(depth, "case");
  }

  void StepBlock(int depth, const Step& step) {
    Indent(depth);
    Text("(step ");
    Int(step.number);
    Newline();
    if (step.is_goto()) {
      Indent(depth + 1);
      Text("(goto ");
      Int(*step.goto_step);
      Text(")\n");
    } else {
      ConditionSetBlock(depth + 1, "precondition", step.precondition);
      ConditionSetBlock(depth + 1, "postcondition", step.postcondition);
      if (step.cases.empty()) {
        Line(depth + 1, "(application-knowledge)");
      } else {
        Line(depth + 1, "(application-knowledge");
        for (const Case& c : step.cases) CaseBlock(depth + 2, c);
        Close(depth + 1, "application-knowledge");
      }
    }
    Close(depth, absl::StrCat("step ", step.number));
  }

 private:
  std::string* out_;
};

}  // namespace

void AppendNumber(double value, std::string* out) {
  if (value == 0) value = 0;  // "-0" and "0" are one number
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), value);
  out->append(buf, end);
}

std::string FormatNumber(double value) {
  std::string s;
  AppendNumber(value, &s);
  return s;
}

void AppendArgs(const std::vector<Arg>& args, std::string* out) {
  for (const Arg& a : args) {
    out->push_back(' ');
    if (a.is_number()) {
      AppendNumber(a.number, out);
    } else {
      out->append(a.symbol);
    }
  }
}

std::string PrintPlan(const Plan& plan) {
  std::string out;
  out.reserve(1024 + plan.CaseCount() * 320);
  Writer w(&out);
  w.Line(0, absl::StrCat("(plan ", plan.name));
  if (plan.success != 0 || plan.failure != 0) {
    w.CountLine(1, "success", plan.success);
    w.CountLine(1, "failure", plan.failure);
  }
  if (plan.rotation_limit) {
    w.Indent(1);
    w.Text("(rotation-limit ");
    w.Number(plan.rotation_limit->max_rotation);
    w.Text(" ");
    w.Number(plan.rotation_limit->increment);
    w.Text(")\n");
  }
  for (const Step& step : plan.steps) w.StepBlock(1, step);
  w.Close(0, absl::StrCat("plan ", plan.name));
  return out;
}

std::string PlanHash(const Plan& plan) { return TextHash(PrintPlan(plan)); }

std::string TextHash(const std::string& text) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_Digest(text.data(), text.size(), digest, &len, EVP_sha256(), nullptr);
  return absl::StrCat("sha256:", absl::BytesToHexString(absl::string_view(
                                     reinterpret_cast<const char*>(digest), len)));
}

}  // namespace mural::plans
