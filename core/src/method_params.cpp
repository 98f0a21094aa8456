#include "palpate/core/method_params.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <set>
#include <sstream>
#include <vector>

#include "palpate/core/error.h"

namespace palpate {

namespace {

using nlohmann::json;

std::string name(const ParamSpec& spec) {
  return std::string("method.") + spec.section + "." + spec.key;
}

// Whole numbers as such ("1000000", not "1e+06"); the top of uint64 as 2^64 - 1.
std::string numberText(double v) {
  if (v >= 18446744073709551615.0) return "2^64 - 1";
  std::ostringstream os;
  if (v == std::floor(v) && std::fabs(v) < 1e15) {
    os << static_cast<long long>(v);
  } else {
    os << v;
  }
  return os.str();
}

// A value as a message shows it; bytes that are not UTF-8 come out as U+FFFD, never a throw.
std::string shown(const json& v) { return v.dump(-1, ' ', false, json::error_handler_t::replace); }

std::string rangeText(const ParamSpec& spec) {
  return "[" + numberText(spec.lo) + ", " + numberText(spec.hi) + "]";
}

// Collects every spec, in description order.
struct SpecList {
  std::vector<ParamSpec> specs;
  template <typename T>
  void operator()(const ParamSpec& spec, T&) {
    specs.push_back(spec);
  }
};

const std::vector<ParamSpec>& allSpecs() {
  static const std::vector<ParamSpec> specs = [] {
    MethodParams p;
    SpecList list;
    serialize(p, list);
    return list.specs;
  }();
  return specs;
}

bool inRange(const ParamSpec& spec, double v) { return v >= spec.lo && v <= spec.hi; }

// Checks every field against its range.
struct Validator {
  template <typename T>
  void operator()(const ParamSpec& spec, const T& v) {
    if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, OrientationRanking>) {
      return;
    } else {
      if (!inRange(spec, static_cast<double>(v)) ||
          (std::is_floating_point_v<T> && !std::isfinite(static_cast<double>(v)))) {
        std::ostringstream os;
        os << name(spec) << " must be a number in " << rangeText(spec) << ", got " << v;
        throw Error(os.str());
      }
    }
  }
};

// Reads one section of the study file's method block.
struct StudyReader {
  std::string section;
  json node;  // the section's mapping (empty object when absent)

  const json* value(const ParamSpec& spec) const {
    if (spec.section != section || !spec.in_study || !node.contains(spec.key)) return nullptr;
    return &node.at(spec.key);
  }

  double number(const ParamSpec& spec, const json& v) const {
    // A "none" value (lo_means_none) is written by leaving the key out: in a study file the range
    // starts above it, and 0 and -3 get the same message.
    const double lo = spec.lo_means_none ? spec.lo + 1 : spec.lo;
    if (!v.is_number() || !(v.get<double>() >= lo && v.get<double>() <= spec.hi)) {
      std::ostringstream os;
      os << name(spec) << " must be a number in ["
         << numberText(lo) << ", " << numberText(spec.hi) << "], got " << shown(v);
      if (spec.lo_means_none) os << "; leave the key out for none (" << spec.help << ")";
      throw Error(os.str());
    }
    return v.get<double>();
  }

  template <typename T>
  void operator()(const ParamSpec& spec, T& field) {
    const json* v = value(spec);
    if (!v) return;
    if constexpr (std::is_same_v<T, bool>) {
      if (!v->is_boolean()) throw Error(name(spec) + " must be true or false, got " + shown(*v));
      field = v->get<bool>();
    } else if constexpr (std::is_same_v<T, OrientationRanking>) {
      if (!v->is_string()) throw Error(name(spec) + " must be text, got " + shown(*v));
      field = orientationRankingFromString(v->get<std::string>());
    } else if constexpr (std::is_floating_point_v<T>) {
      field = number(spec, *v);
    } else {
      const double d = number(spec, *v);
      if (d != std::floor(d)) throw Error(name(spec) + " must be a whole number, got " + shown(*v));
      field = static_cast<T>(d);
    }
  }
};

// Writes the saliency section's summary keys.
struct SummaryWriter {
  json out = json::object();
  template <typename T>
  void operator()(const ParamSpec& spec, const T& v) {
    if (std::string(spec.section) != "saliency" || !spec.in_summary) return;
    if constexpr (std::is_same_v<T, OrientationRanking>) {
      out[spec.summaryKey()] = toString(v);
    } else {
      out[spec.summaryKey()] = v;
    }
  }
};

const char* const kSections[] = {"saliency", "poses", "pool", "selection", "probe"};

}  // namespace

void validateMethodParams(const MethodParams& params) {
  MethodParams copy = params;
  Validator v;
  serialize(copy, v);
  if (params.saliency.supervoxels.seed_resolution < params.saliency.supervoxels.voxel_resolution) {
    throw Error("method.saliency.seed_resolution_m must be >= supervoxel_resolution_m");
  }
  if (params.poses.max_radius < params.poses.min_radius) {
    throw Error("method.poses.max_radius_m must be >= min_radius_m");
  }
  if (!params.poses.from_small_regions && !params.poses.from_supervoxels) {
    throw Error(
        "method.poses: from_small_regions and from_supervoxels are both false, so there would be "
        "no tactile pose; set at least one to true");
  }
}

MethodParams methodParamsFromJson(const json& method) {
  if (!method.is_null() && !method.is_object()) {
    throw Error("method must be a mapping with saliency, poses, pool, selection and probe sections");
  }
  const json root = method.is_null() ? json::object() : method;
  for (const auto& item : root.items()) {
    const std::string key = item.key();  // a named copy: clang's C++17 cannot capture a binding
    if (std::find_if(std::begin(kSections), std::end(kSections),
                     [&](const char* s) { return key == s; }) == std::end(kSections)) {
      throw Error("method." + key +
                  " is not a section (known: saliency, poses, pool, selection, probe)");
    }
  }
  MethodParams p;
  for (const char* section : kSections) {
    StudyReader reader{section, json::object()};
    if (root.contains(section)) {
      reader.node = root.at(section);
      if (!reader.node.is_object()) {
        throw Error(std::string("method.") + section +
                    " must be a mapping of parameters (see docs/architecture.md)");
      }
    }
    std::set<std::string> known;
    for (const ParamSpec& spec : allSpecs()) {
      if (spec.in_study && spec.section == std::string(section)) known.insert(spec.key);
    }
    for (const auto& [key, v] : reader.node.items()) {
      if (!known.count(key)) {
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
        throw Error(std::string("method.") + section + "." + key +
                    " is not a parameter (known: " + list + ")");
      }
    }
    serialize(p, reader);
  }
  validateMethodParams(p);
  return p;
}

json saliencySummaryJson(const SaliencyParams& params) {
  MethodParams p;
  p.saliency = params;
  SummaryWriter w;
  serialize(p, w);
  return w.out;
}

const ParamSpec* findParamByFlag(const std::string& flag) {
  for (const ParamSpec& spec : allSpecs()) {
    if (spec.flag && flag == spec.flag) return &spec;
  }
  return nullptr;
}

const ParamSpec* findParam(const std::string& section, const std::string& key) {
  for (const ParamSpec& spec : allSpecs()) {
    if (section == spec.section && key == spec.key) return &spec;
  }
  return nullptr;
}

std::string checkParamText(const ParamSpec& spec, const std::string& text, bool integral) {
  std::ostringstream range;
  range << "in " << rangeText(spec) << (spec.unit[0] ? std::string(" ") + spec.unit : "");
  const std::string want =
      (integral ? "a whole number " : "a number ") + range.str() + " (" + spec.help + ")";
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) {
    return "'" + text + "' is not " + want;
  }
  errno = 0;
  char* end = nullptr;
  if (integral) {
    // No sign for counts and seeds (strtoull would wrap "-1"); whole numbers only.
    const bool negative = text[0] == '-';
    if (negative && spec.lo >= 0) return "'" + text + "' is negative; it must be " + want;
    const std::size_t digits_from = (text[0] == '-' || text[0] == '+') ? 1 : 0;
    if (digits_from == text.size() ||
        text.find_first_not_of("0123456789", digits_from) != std::string::npos) {
      return "'" + text + "' is not " + want;
    }
    if (negative) {
      const long long v = std::strtoll(text.c_str(), &end, 10);
      if (errno == ERANGE || !inRange(spec, static_cast<double>(v))) {
        return "'" + text + "' is out of range; it must be " + want;
      }
      return "";
    }
    const unsigned long long v = std::strtoull(text.c_str() + digits_from, &end, 10);
    // The seed's range is all of uint64; strtoull reports anything above it.
    if (errno == ERANGE || static_cast<double>(v) > spec.hi || static_cast<double>(v) < spec.lo) {
      return "'" + text + "' is out of range; it must be " + want;
    }
    return "";
  }
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0') return "'" + text + "' is not " + want;
  if (errno == ERANGE || !std::isfinite(v) || !inRange(spec, v)) {
    return "'" + text + "' is out of range; it must be " + want;
  }
  return "";
}

}  // namespace palpate
