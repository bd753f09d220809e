// The dashboard's page, login form, script and style (coordinator/web/), built into the
// binary: cmake/embed_files.cmake writes web_assets.cc from the files at build time.
#ifndef MURAL_COORDINATOR_WEB_ASSETS_H_
#define MURAL_COORDINATOR_WEB_ASSETS_H_

#include "absl/strings/string_view.h"

namespace mural::coordinator::web {

extern const absl::string_view kIndexHtml;     // index.html
extern const absl::string_view kLoginHtml;     // login.html ("<!--message-->": the error)
extern const absl::string_view kDashboardJs;   // dashboard.js
extern const absl::string_view kDashboardCss;  // dashboard.css

}  // namespace mural::coordinator::web

#endif  // MURAL_COORDINATOR_WEB_ASSETS_H_
