#include "palpate/widgets/gl_support.h"

#include <QVTKOpenGLNativeWidget.h>
#include <QOffscreenSurface>
#include <QOpenGLContext>
#include <QOpenGLFunctions>
#include <QSurfaceFormat>

#include "x_display.h"

namespace palpate::widgets {

void setVtkDefaultSurfaceFormat() {
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
}

namespace {
GlSupport unavailable(const QString& reason) {
  GlSupport g;
  g.reason = reason;
  return g;
}

GlSupport probe() {
  if (!qgetenv("PALPATE_NO_GL").isEmpty() && qgetenv("PALPATE_NO_GL") != "0") {
    return unavailable("OpenGL is disabled by PALPATE_NO_GL.");
  }
  // Qt's platforms open their X connection once, without a retry: hold ours first so the
  // server is not resetting when Qt connects (x_display.h). Wayland needs no DISPLAY.
  if (!qgetenv("DISPLAY").isEmpty()) detail::heldXDisplay(nullptr);
  const QSurfaceFormat want = QVTKOpenGLNativeWidget::defaultFormat();
  QOpenGLContext context;
  context.setFormat(want);
  if (!context.create()) {
    return unavailable(
        "No OpenGL context could be created (no X display? Run on a desktop, or under Xvfb "
        "with DISPLAY set).");
  }
  QOffscreenSurface surface;
  surface.setFormat(context.format());
  surface.create();
  if (!surface.isValid() || !context.makeCurrent(&surface)) {
    return unavailable("An OpenGL context exists but cannot be made current on this platform.");
  }
  const QSurfaceFormat got = context.format();
  const auto* name = context.functions()->glGetString(GL_RENDERER);
  const QString renderer = name ? QString::fromLatin1(reinterpret_cast<const char*>(name)) : "";
  context.doneCurrent();
  if (got.version() < qMakePair(3, 2)) {
    return unavailable(QString("OpenGL %1.%2 found; the 3D view needs 3.2 or newer.")
                           .arg(got.majorVersion())
                           .arg(got.minorVersion()));
  }
  GlSupport ok;
  ok.available = true;
  ok.renderer = renderer;
  for (const char* cpu : {"llvmpipe", "softpipe", "swrast", "Software Rasterizer"}) {
    ok.software = ok.software || renderer.contains(cpu, Qt::CaseInsensitive);
  }
  return ok;
}
}  // namespace

GlSupport probeOpenGl() {
  static const GlSupport cached = probe();
  return cached;
}

}  // namespace palpate::widgets
