#pragma once

#include <QString>

namespace palpate::widgets {

struct GlSupport {
  bool available = false;
  QString reason;         // why not, in words a user can act on
  QString renderer;       // GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
  bool software = false;  // a CPU rasterizer (Mesa llvmpipe / softpipe / swrast)
};

// Whether the 3D view can run: an OpenGL 3.2 core context (VTK's need) can be created and made
// current on this platform. With QT_QPA_PLATFORM=offscreen and no X display there is none, and
// the GUI shows "3D view unavailable" instead of crashing. PALPATE_NO_GL=1 forces the fallback.
// Needs a QGuiApplication. The answer is computed once and cached.
GlSupport probeOpenGl();

// Sets the default surface format VTK needs; call before constructing the QApplication.
void setVtkDefaultSurfaceFormat();

}  // namespace palpate::widgets
