#pragma once

// The commands that draw (Qt, VTK): they live in the palpate-gui executable, which `palpate`
// runs for them with the same arguments (docs/architecture.md "The two executables"). The
// headless `palpate` lists them in its --help with these descriptions; palpate-gui registers them
// with the same.

#include <cstring>

namespace palpate::app {

struct GuiCommand {
  const char* name;
  const char* description;
};

inline constexpr GuiCommand kGuiCommands[] = {
    {"figures", "Regenerate the paper's figures (Figs. 1-3, 6, 7, Table I) on the bundled data"},
    {"gui", "Open the desktop tool (what `palpate` with no arguments does)"},
    {"render",
     "Screenshot of the 3D view to PNG, headless (needs an X display: run under Xvfb, e.g. "
     "xvfb-run -a palpate render ...)"},
};

// palpate-gui's hidden command that writes a study report's Fig. 7 plots (`palpate study report`
// runs it).
inline constexpr const char* kStudyPlotsCommand = "study-plots";
// Likewise for `palpate study sweep-report`'s plots.
inline constexpr const char* kSweepPlotsCommand = "sweep-plots";

inline const char* guiCommandDescription(const char* name) {
  for (const GuiCommand& c : kGuiCommands) {
    if (std::strcmp(c.name, name) == 0) return c.description;
  }
  return "";
}

}  // namespace palpate::app
