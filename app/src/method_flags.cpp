#include "method_flags.h"

#include <cctype>
#include <map>
#include <string>
#include <type_traits>

#include "palpate/core/error.h"

namespace palpate::app {

namespace {

CLI::Validator specCheck(const ParamSpec& spec, bool integral) {
  return CLI::Validator(
      [spec, integral](std::string& text) { return checkParamText(spec, text, integral); },
      integral ? "WHOLE NUMBER" : "NUMBER");
}

// Binds the field whose spec has the wanted flag.
struct FlagBinder {
  CLI::App* cmd;
  std::string flag;
  CLI::Option* option = nullptr;

  template <typename T>
  void operator()(const ParamSpec& spec, T& field) {
    if (!spec.flag || flag != spec.flag) return;
    if constexpr (std::is_same_v<T, bool>) {
      option = cmd->add_flag(spec.flag, field, spec.help);
    } else if constexpr (std::is_same_v<T, OrientationRanking>) {
      option =
          cmd->add_option_function<std::string>(
                 spec.flag,
                 [&field](const std::string& text) { field = orientationRankingFromString(text); },
                 spec.help)
              ->check(CLI::IsMember({"phi", "geodesic", "jaw_symmetric"}))
              ->default_str(toString(field));
    } else {
      option = cmd->add_option(spec.flag, field, spec.help)
                   ->check(specCheck(spec, std::is_integral_v<T>))
                   ->capture_default_str();
    }
  }
};

}  // namespace

CLI::Option* addMethodFlag(CLI::App* cmd, MethodParams& params, const std::string& flag) {
  FlagBinder binder{cmd, flag};
  serialize(params, binder);
  if (!binder.option) throw InternalError("no method parameter has the flag " + flag);
  return binder.option;
}

namespace {

// The description's check for `spec` with its help replaced by `what` (the message's remedy).
CLI::Validator checkAs(ParamSpec spec, const std::string& what, bool integral) {
  return CLI::Validator(
      [spec, what, integral](std::string& text) {
        ParamSpec s = spec;
        s.help = what.c_str();
        return checkParamText(s, text, integral);
      },
      integral ? "WHOLE NUMBER" : "NUMBER");
}

}  // namespace

CLI::Validator wholeNumberIn(long long lo, long long hi, const std::string& what) {
  return checkAs({"", "", "", static_cast<double>(lo), static_cast<double>(hi), "", ""}, what,
                 true);
}

CLI::Validator numberIn(double lo, double hi, const std::string& what) {
  return checkAs({"", "", "", lo, hi, "", ""}, what, false);
}

CLI::Validator seedNumber(const std::string& what) {
  const ParamSpec* seed = findParamByFlag("--seed");
  if (!seed) throw InternalError("the pool seed is not described");
  return checkAs(*seed, what, true);
}

const char* segmentationName(ScenePrep::Segmentation mode) {
  return mode == ScenePrep::Segmentation::kConvexity ? "convexity" : "euclidean";
}

CLI::Option* addSegmentationFlag(CLI::App* cmd, ScenePrep::Segmentation& mode) {
  std::map<std::string, ScenePrep::Segmentation> names;
  for (auto m : {ScenePrep::Segmentation::kConvexity, ScenePrep::Segmentation::kEuclidean}) {
    names.emplace(segmentationName(m), m);
  }
  return cmd
      ->add_option("--segmentation", mode,
                   "How clusters become objects. convexity: each cluster is cut into its convex "
                   "parts, so objects in contact come apart; euclidean: one object per cluster "
                   "(docs/method.md, Preprocessing)")
      // The mode's name to its value, with a message that names the modes (CLI11's own checked
      // transformer says "Check magic value in {...} FAILED").
      ->transform(CLI::Validator(
          [names](std::string& value) -> std::string {
            std::string lower = value;
            for (char& ch : lower)
              ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
            const auto it = names.find(lower);
            if (it == names.end()) {
              return "'" + value +
                     "' is not a segmentation mode; use convexity (objects in contact come "
                     "apart) or euclidean (one object per cluster)";
            }
            value = std::to_string(static_cast<int>(it->second));
            return "";
          },
          "convexity|euclidean"))
      ->default_str(segmentationName(ScenePrep{}.segmentation));
}

}  // namespace palpate::app
