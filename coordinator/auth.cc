#include "coordinator/auth.h"

#include "absl/strings/match.h"

namespace mural::coordinator {

bool SameToken(absl::string_view a, absl::string_view b) {
  if (a.size() != b.size()) return false;
  volatile unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    diff = diff | static_cast<unsigned char>(a[i] ^ b[i]);
  }
  return diff == 0;
}

Role RoleOf(const Tokens& tokens, absl::string_view token) {
  const bool user = !tokens.user.empty() && SameToken(token, tokens.user);
  const bool worker = !tokens.worker.empty() && SameToken(token, tokens.worker);
  const bool viewer = !tokens.viewer.empty() && SameToken(token, tokens.viewer);
  if (user) return Role::kUser;
  if (worker) return Role::kWorker;
  if (viewer) return Role::kViewer;
  return Role::kNone;
}

std::optional<absl::string_view> BearerToken(absl::string_view authorization) {
  constexpr absl::string_view kBearer = "Bearer ";
  if (!absl::StartsWithIgnoreCase(authorization, kBearer)) return std::nullopt;
  return authorization.substr(kBearer.size());
}

absl::Status Permit(Role role, Access access) {
  switch (role) {
    case Role::kNone:
      return absl::UnauthenticatedError("unknown token");
    case Role::kUser:
      if (access != Access::kWorker) return absl::OkStatus();
      return absl::PermissionDeniedError("a user token cannot call the worker API");
    case Role::kViewer:
      if (access == Access::kRead) return absl::OkStatus();
      return absl::PermissionDeniedError(access == Access::kWrite
                                             ? "a viewer token is read-only"
                                             : "a viewer token cannot call the worker API");
    case Role::kWorker:
      if (access == Access::kWorker) return absl::OkStatus();
      return absl::PermissionDeniedError("a worker token cannot call the user API");
  }
  return absl::UnauthenticatedError("unknown token");
}

absl::string_view RoleName(Role role) {
  switch (role) {
    case Role::kUser:
      return "user";
    case Role::kViewer:
      return "viewer";
    case Role::kWorker:
      return "worker";
    case Role::kNone:
      break;
  }
  return "none";
}

}  // namespace mural::coordinator
