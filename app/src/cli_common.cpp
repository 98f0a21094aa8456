#include "cli_common.h"

#include <cmath>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "palpate/core/error.h"

namespace palpate::app {

Eigen::Vector3d parseVector3(const std::string& text, const std::string& what) {
  std::string s = text;
  for (char& c : s)
    if (c == ',') c = ' ';
  std::istringstream is(s);
  Eigen::Vector3d v;
  if (!(is >> v.x() >> v.y() >> v.z()) || !v.allFinite()) {
    throw Error(what + ": '" + text + "' is not three finite numbers 'x,y,z' (metres)");
  }
  std::string rest;
  if (is >> rest) throw Error(what + ": '" + text + "' has more than three numbers");
  return v;
}

void labelColor(int label, std::uint8_t& r, std::uint8_t& g, std::uint8_t& b) {
  if (label < 0) {
    r = g = b = 128;
    return;
  }
  // Golden-angle hues give neighbouring labels distinct colours.
  const double h = std::fmod(label * 137.508, 360.0) / 60.0;
  const double s = 0.75, v = 0.95;
  const double c = v * s, x = c * (1 - std::abs(std::fmod(h, 2.0) - 1)), m = v - c;
  double rr = 0, gg = 0, bb = 0;
  switch (static_cast<int>(h)) {
    case 0: rr = c; gg = x; break;
    case 1: rr = x; gg = c; break;
    case 2: gg = c; bb = x; break;
    case 3: gg = x; bb = c; break;
    case 4: rr = x; bb = c; break;
    default: rr = c; bb = x; break;
  }
  r = static_cast<std::uint8_t>(255 * (rr + m));
  g = static_cast<std::uint8_t>(255 * (gg + m));
  b = static_cast<std::uint8_t>(255 * (bb + m));
}

std::vector<std::string> injectiveNames(const std::vector<std::string>& inputs,
                                        const std::vector<std::vector<std::string>>& candidates) {
  PALPATE_CHECK(inputs.size() == candidates.size(), "injectiveNames: one candidate list per input");
  std::vector<std::size_t> level(inputs.size(), 0);
  auto name = [&](std::size_t i) { return candidates[i].at(level[i]); };
  for (bool changed = true; changed;) {
    changed = false;
    std::map<std::string, std::vector<std::size_t>> holders;
    for (std::size_t i = 0; i < inputs.size(); ++i) holders[name(i)].push_back(i);
    for (const auto& [n, who] : holders) {
      if (who.size() < 2) continue;
      // An input that has this name as an earlier choice than all the others keeps it (obj_pcd.pcd
      // keeps obj_pcd when obj.pcd reaches it as a second choice); the others move on.
      std::size_t lowest = level[who[0]], at_lowest = 0;
      for (std::size_t i : who) lowest = std::min(lowest, level[i]);
      for (std::size_t i : who) at_lowest += level[i] == lowest;
      bool moved = false;
      for (std::size_t i : who) {
        if (at_lowest == 1 && level[i] == lowest) continue;
        if (level[i] + 1 < candidates[i].size()) {
          ++level[i];
          moved = changed = true;
        }
      }
      if (!moved) {
        const std::string& a = inputs[who[0]];
        const std::string& b = inputs[who[1]];
        throw Error(a == b ? "the input '" + a + "' is given twice; give each input once"
                           : "the inputs '" + a + "' and '" + b + "' would both write to '" + n +
                                 "'; rename one of them (nothing was written)");
      }
    }
  }
  std::vector<std::string> out;
  for (std::size_t i = 0; i < inputs.size(); ++i) out.push_back(name(i));
  return out;
}

}  // namespace palpate::app
