// ScanField (§4.1): look around once, with the body or with the neck only.
//
//   agenda.Push(std::make_unique<ScanField>(/*use_body=*/false));
#ifndef MURAL_AGENT_SKILLS_SCAN_FIELD_H_
#define MURAL_AGENT_SKILLS_SCAN_FIELD_H_

#include <string>

#include "agent/skills/skill.h"

namespace mural::agent {

// Look around once: with the body (six turns of 60 degrees) or only the neck (a sweep
// from -90 to +90 degrees and back to the front).
class ScanField : public Skill {
 public:
  explicit ScanField(bool use_body) : use_body_(use_body) {}
  std::string name() const override { return "scan-field"; }
  Status Execute(const Context& ctx) override;

 private:
  bool use_body_;
  int step_ = 0;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_SCAN_FIELD_H_
