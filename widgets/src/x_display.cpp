// Kept apart: Xlib's macros (None, Status, Bool) clash with VTK and Qt headers.
#include "x_display.h"

#include <chrono>
#include <cstdlib>
#include <mutex>
#include <thread>

#include "palpate/widgets/offscreen_render.h"
// Last: Xlib's macros (Success, None, Status) break Eigen, VTK and Qt headers.
#include <X11/Xlib.h>

namespace palpate::widgets {
namespace detail {

void* heldXDisplay(std::string* reason) {
  static std::mutex mutex;
  static Display* held = nullptr;
  const std::lock_guard<std::mutex> lock(mutex);
  if (held) return held;
  const char* name = std::getenv("DISPLAY");
  if (!name || !*name) {
    if (reason) *reason = "DISPLAY is not set";
    return nullptr;
  }
  // 2 s in all: a server reset (or a server still starting) takes well under that.
  for (int attempt = 0; attempt < 40; ++attempt) {
    if ((held = XOpenDisplay(name))) return held;  // never closed: see the header
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (reason) *reason = std::string("the X display '") + name + "' does not answer";
  return nullptr;
}

}  // namespace detail

bool xDisplayAvailable(std::string* reason) { return detail::heldXDisplay(reason) != nullptr; }

}  // namespace palpate::widgets
