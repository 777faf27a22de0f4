// The view's HTTP side (cpp-httplib): the embedded page, the live or replayed data as JSON, and
// the gated control requests. Every answer carries a Content-Security-Policy that lets the page
// load and connect to this server only.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "bytewrist/kinematics/workspace.hpp"
#include "control_gate.hpp"
#include "live_feed.hpp"
#include "replay.hpp"
#include "wrist_drawing.hpp"

// After Eigen (through wrist_drawing.hpp): httplib.h brings <resolv.h>, whose macro _res would
// rename a parameter of Eigen's own headers.
#include <httplib.h>

namespace bytewrist::view {

struct ViewSetup {
  std::string socket;  // the daemon's
  bool control = false;
  std::string token;    // with control: what a control request must carry
  nlohmann::json info;  // what /api/info answers (the page's configuration)
  const WristDrawing* drawing = nullptr;
  const kinematics::Workspace* workspace = nullptr;
  const LiveFeed* feed = nullptr;  // live; or
  const Replay* replay = nullptr;  // --replay
};

// The Content-Security-Policy of every answer.
inline constexpr const char* kContentSecurityPolicy =
    "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' data:; "
    "connect-src 'self'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'";

// The header a control request carries its token in.
inline constexpr const char* kTokenHeader = "X-Bytewrist-Token";

void add_routes(httplib::Server& server, const ViewSetup& setup);

}  // namespace bytewrist::view
