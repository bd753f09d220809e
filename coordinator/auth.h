// Who a caller of the coordinator is, from its bearer token: one rule for the gRPC services
// (coordinator/service.h) and the HTTP dashboard and API (coordinator/dashboard.h).
//
//   Role role = RoleOf(tokens, *BearerToken("Bearer abc..."));
//   if (absl::Status s = Permit(role, Access::kRead); !s.ok()) ... refuse ...
//
// Three roles: the user (everything on the user API), the viewer (its read-only part: jobs,
// workers, reports, downloads; never submit or cancel) and the worker (the worker API).
// Tokens are compared in time that depends on their lengths only.
#ifndef MURAL_COORDINATOR_AUTH_H_
#define MURAL_COORDINATOR_AUTH_H_

#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace mural::coordinator {

// The tokens of the roles; an empty one admits nobody (the viewer's, unless configured).
// The daemon requires them to differ.
struct Tokens {
  std::string user, worker;
  std::string viewer{};
};

enum class Role { kNone, kUser, kViewer, kWorker };
// What a method needs: the user role (submit, cancel), any reader (user or viewer), or the
// worker role.
enum class Access { kWrite, kRead, kWorker };

// Whether two tokens are equal, in time that depends on their lengths only, not on where
// they first differ: a caller timing refusals learns nothing about a token's bytes.
bool SameToken(absl::string_view a, absl::string_view b);

// The role `token` has (kNone for an unknown or empty one). Every role's token is compared,
// whichever matches: the time does not tell which role a token has.
Role RoleOf(const Tokens& tokens, absl::string_view token);

// The token of an `authorization` value "Bearer TOKEN" (the scheme in any case, RFC 6750);
// nullopt for any other value.
std::optional<absl::string_view> BearerToken(absl::string_view authorization);

// OK when `role` may do what `access` names; UNAUTHENTICATED for kNone ("unknown token"),
// PERMISSION_DENIED with the reason otherwise.
absl::Status Permit(Role role, Access access);

// "user", "viewer", "worker", "none".
absl::string_view RoleName(Role role);

}  // namespace mural::coordinator

#endif  // MURAL_COORDINATOR_AUTH_H_
