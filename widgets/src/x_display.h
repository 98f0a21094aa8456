#pragma once

#include <string>

namespace palpate::widgets::detail {

// The process's own X connection, opened once (with retries) and held until exit. An X server
// resets when its last client disconnects and drops every connection that arrives during the
// reset without a reply (Xvfb here: a display check that opened and closed its connection made
// Qt's or VTK's next XOpenDisplay fail in 2-6 of 240 parallel runs). While this connection is
// open the server has a client, so the connections Qt and VTK open after it find a server that
// answers. Returns the Display* as void* (Xlib's macros stay out of VTK and Qt code), or null
// with `reason`. Thread-safe; see docs/architecture.md (rendering without a desktop).
void* heldXDisplay(std::string* reason);

}  // namespace palpate::widgets::detail
