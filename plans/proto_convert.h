// Lossless conversion between the plan model and its wire form (proto/mural/v1/plan.proto).
//
//   mural::v1::Plan wire = ToProto(plan);
//   absl::StatusOr<Plan> back = FromProto(wire);   // back == plan
//
// FromProto checks what the wire can carry but the model cannot (an argument with neither
// symbol nor number, integers out of range) and then runs ValidatePlan, so a plan that
// arrives over the network is held to the same rules as one read from a file.
#ifndef MURAL_PLANS_PROTO_CONVERT_H_
#define MURAL_PLANS_PROTO_CONVERT_H_

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "mural/v1/plan.pb.h"
#include "plans/model.h"
#include "plans/stats.h"

namespace mural::plans {

mural::v1::Plan ToProto(const Plan& plan);
// One case (a trial's retained case crosses the wire alone). `where` prefixes errors.
mural::v1::Case ToProto(const Case& c);
absl::StatusOr<Case> FromProto(const mural::v1::Case& proto, absl::string_view where);
absl::StatusOr<Plan> FromProto(const mural::v1::Plan& proto, absl::string_view source = "<proto>");

mural::v1::PlanStats ToProto(const PlanStats& stats);

}  // namespace mural::plans

#endif  // MURAL_PLANS_PROTO_CONVERT_H_
