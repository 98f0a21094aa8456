#include "palpate/study/sweep.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <set>
#include <type_traits>

#include <yaml-cpp/yaml.h>

#include "palpate/core/error.h"
#include "palpate/core/method_params.h"

namespace palpate::study {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A value as a study file would hold it: a whole number, a number, true/false or a word.
json parseValue(const std::string& text) {
  if (text == "true") return true;
  if (text == "false") return false;
  try {
    std::size_t used = 0;
    const long long i = std::stoll(text, &used);
    if (used == text.size()) return i;
  } catch (const std::exception&) {
  }
  try {
    std::size_t used = 0;
    const double d = std::stod(text, &used);
    if (used == text.size()) return d;
  } catch (const std::exception&) {
  }
  return text;
}

// "method.probe.squeeze_force_n" -> {"method", "probe", "squeeze_force_n"}.
std::vector<std::string> keyPath(const std::string& key) {
  std::vector<std::string> parts;
  std::size_t at = 0;
  for (std::size_t dot; (dot = key.find('.', at)) != std::string::npos; at = dot + 1) {
    parts.push_back(key.substr(at, dot - at));
  }
  parts.push_back(key.substr(at));
  return parts;
}

bool folderSafe(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_';
  });
}

// The value a method key has in the study: as the file writes it, else the parameter's default.
struct DefaultOf {
  std::string section, key;
  json value;
  template <typename T>
  void operator()(const ParamSpec& spec, T& field) {
    if (section != spec.section || key != spec.key) return;
    if constexpr (std::is_same_v<T, bool>) {
      value = field;
    } else if constexpr (std::is_arithmetic_v<T>) {
      value = field;
    }
  }
};

json studyValue(const StudyDefinition& def, const SweepKey& k) {
  const std::vector<std::string> p = keyPath(k.key);
  if (k.analysis) {
    const json all = analysisSettingsJson(analysisSettingsFromJson(def.analysis));
    const json* at = &all;
    for (std::size_t i = 1; i < p.size(); ++i) {
      if (!at->is_object() || !at->contains(p[i])) {
        throw Error("--vary " + k.key + ": the analysis section has no such key; the keys are " +
                    all.dump());
      }
      at = &(*at)[p[i]];
    }
    return *at;
  }
  if (p.size() != 3 || !findParam(p[1], p[2])) {
    throw Error("--vary " + k.key +
                ": not a key of the study file's method section (method.<section>.<key>, e.g. "
                "method.probe.squeeze_force_n; docs/architecture.md \"The parameter "
                "description\" lists them)");
  }
  if (def.method.contains(p[1]) && def.method[p[1]].contains(p[2])) return def.method[p[1]][p[2]];
  MethodParams params = methodParamsFromJson(def.method);
  DefaultOf visitor{p[1], p[2], nullptr};
  serialize(params, visitor);
  return visitor.value;
}

std::string settingText(const SweepKey& k, std::size_t value_index) {
  const std::string key = k.key.substr(k.key.find('.') + 1);  // without method. / analysis.
  return key + "=" + k.texts[value_index];
}

SweepCombination makeCombination(const SweepSpec& spec, const std::vector<std::size_t>& choice,
                                 const std::vector<json>& defaults) {
  SweepCombination c;
  std::string name, store;
  c.is_default = true;
  for (std::size_t i = 0; i < spec.keys.size(); ++i) {
    if (choice[i] == SIZE_MAX) continue;  // one at a time: this key at the study's value
    const SweepKey& k = spec.keys[i];
    c.settings.emplace_back(k.key, k.values[choice[i]]);
    if (k.values[choice[i]] != defaults[i]) c.is_default = false;
    const std::string part = settingText(k, choice[i]);
    name += (name.empty() ? "" : "__") + part;
    if (!k.analysis) store += (store.empty() ? "" : "__") + part;
  }
  c.name = name.empty() ? "default" : name;
  c.store = store.empty() ? "default" : store;
  return c;
}

std::vector<std::vector<std::size_t>> choices(const SweepSpec& spec,
                                              const std::vector<json>& defaults) {
  std::vector<std::vector<std::size_t>> out;
  const std::size_t n = spec.keys.size();
  if (spec.one_at_a_time) {
    out.push_back(std::vector<std::size_t>(n, SIZE_MAX));
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t v = 0; v < spec.keys[i].values.size(); ++v) {
        if (spec.keys[i].values[v] == defaults[i]) continue;  // that is "default"
        std::vector<std::size_t> c(n, SIZE_MAX);
        c[i] = v;
        out.push_back(c);
      }
    }
    return out;
  }
  std::vector<std::size_t> c(n, 0);
  for (;;) {
    out.push_back(c);
    std::size_t i = n;
    while (i > 0 && ++c[i - 1] == spec.keys[i - 1].values.size()) c[--i] = 0;
    if (i == 0) return out;
  }
}

}  // namespace

SweepKey parseSweepKey(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw Error("--vary '" + text +
                "': expected KEY=V1,V2,... (e.g. method.probe.squeeze_force_n=20,40)");
  }
  SweepKey k;
  k.key = text.substr(0, eq);
  const std::vector<std::string> p = keyPath(k.key);
  if (p.size() < 3 || (p[0] != "method" && p[0] != "analysis") ||
      std::any_of(p.begin(), p.end(), [](const std::string& s) { return s.empty(); })) {
    throw Error("--vary '" + text +
                "': the key must be method.<section>.<key> or analysis.<section>.<key> (e.g. "
                "method.selection.n_per_pose, analysis.glcm.levels)");
  }
  k.analysis = p[0] == "analysis";
  const std::string list = text.substr(eq + 1);
  std::size_t at = 0;
  for (;;) {
    const std::size_t comma = list.find(',', at);
    const std::string v =
        list.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    if (!folderSafe(v)) {
      throw Error("--vary '" + text + "': value '" + v +
                  "' is empty or has characters other than letters, digits, '.', '-' and '_' "
                  "(each value names a folder)");
    }
    if (std::find(k.texts.begin(), k.texts.end(), v) != k.texts.end()) {
      throw Error("--vary '" + text + "': value '" + v + "' is listed twice");
    }
    k.texts.push_back(v);
    k.values.push_back(parseValue(v));
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  return k;
}

StudyDefinition combinationDefinition(const StudyDefinition& def, const SweepCombination& c,
                                      bool method_keys_only) {
  YAML::Node root = YAML::Load(def.source_text);
  for (const auto& [key, value] : c.settings) {
    const std::vector<std::string> p = keyPath(key);
    if (method_keys_only && p[0] != "method") continue;
    YAML::Node node = root;  // reset() rebinds; '=' would overwrite what it refers to
    for (std::size_t i = 0; i + 1 < p.size(); ++i) {
      YAML::Node child = node[p[i]];
      node.reset(child);
    }
    node[p.back()] =
        value.is_string() ? YAML::Node(value.get<std::string>()) : YAML::Node(value.dump());
  }
  YAML::Emitter out;
  out << root;
  const std::string text = std::string(out.c_str()) + "\n";
  try {
    return parseStudyDefinition(text, def.source_path);
  } catch (const Error& e) {
    throw Error("sweep combination " + c.name + ": " + e.what());
  }
}

SweepPlan planSweep(const StudyDefinition& def, const SweepSpec& spec) {
  if (spec.keys.empty()) throw Error("a sweep needs at least one --vary KEY=V1,V2,...");
  SweepPlan plan;
  plan.study_path = def.source_path;
  plan.study_hash = definitionHash(def.source_text);
  plan.spec = spec;
  std::vector<json> defaults;
  std::set<std::string> seen;
  for (const SweepKey& k : spec.keys) {
    if (!seen.insert(k.key).second) throw Error("--vary " + k.key + " is given twice");
    defaults.push_back(studyValue(def, k));
    plan.defaults.emplace_back(k.key, defaults.back());
  }
  for (const auto& choice : choices(spec, defaults)) {
    SweepCombination c = makeCombination(spec, choice, defaults);
    combinationDefinition(def, c, false);  // validates every value before anything runs
    if (std::find(plan.stores.begin(), plan.stores.end(), c.store) == plan.stores.end()) {
      plan.stores.push_back(c.store);
    }
    plan.combinations.push_back(std::move(c));
  }
  return plan;
}

json sweepPlanJson(const SweepPlan& plan) {
  json keys = json::array(), defaults = json::object(), combos = json::array();
  for (const SweepKey& k : plan.spec.keys) {
    keys.push_back(
        {{"key", k.key}, {"values", k.values}, {"texts", k.texts}, {"analysis", k.analysis}});
  }
  for (const auto& [k, v] : plan.defaults) defaults[k] = v;
  for (const SweepCombination& c : plan.combinations) {
    json settings = json::array();
    for (const auto& [k, v] : c.settings) settings.push_back({{"key", k}, {"value", v}});
    combos.push_back(
        {{"name", c.name}, {"store", c.store}, {"default", c.is_default}, {"settings", settings}});
  }
  return {{"palpate_sweep", 1},
          {"study", plan.study_path},
          {"study_hash", plan.study_hash},
          {"design", plan.spec.one_at_a_time ? "one_at_a_time" : "factorial"},
          {"keys", keys},
          {"defaults", defaults},
          {"stores", plan.stores},
          {"combinations", combos}};
}

SweepPlan sweepPlanFromJson(const json& j) {
  SweepPlan plan;
  try {
    if (j.at("palpate_sweep").get<int>() != 1) throw Error("format is not 1");
    plan.study_path = j.at("study").get<std::string>();
    plan.study_hash = j.at("study_hash").get<std::string>();
    plan.spec.one_at_a_time = j.at("design").get<std::string>() == "one_at_a_time";
    for (const json& k : j.at("keys")) {
      SweepKey key;
      key.key = k.at("key").get<std::string>();
      key.values = k.at("values").get<std::vector<json>>();
      key.texts = k.at("texts").get<std::vector<std::string>>();
      key.analysis = k.at("analysis").get<bool>();
      plan.spec.keys.push_back(key);
      plan.defaults.emplace_back(key.key, j.at("defaults").at(key.key));
    }
    plan.stores = j.at("stores").get<std::vector<std::string>>();
    for (const json& c : j.at("combinations")) {
      SweepCombination combo;
      combo.name = c.at("name").get<std::string>();
      combo.store = c.at("store").get<std::string>();
      combo.is_default = c.at("default").get<bool>();
      for (const json& s : c.at("settings")) {
        combo.settings.emplace_back(s.at("key").get<std::string>(), s.at("value"));
      }
      plan.combinations.push_back(combo);
    }
  } catch (const json::exception& e) {
    throw Error(std::string("not a sweep plan (sweep.json): ") + e.what());
  }
  return plan;
}

SweepShard parseSweepShard(const std::string& text) {
  SweepShard s;
  const auto slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument(text);
    std::size_t u1 = 0, u2 = 0;
    const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
    s.index = std::stoi(a, &u1);
    s.count = std::stoi(b, &u2);
    if (u1 != a.size() || u2 != b.size() || !std::isdigit(static_cast<unsigned char>(a[0])) ||
        !std::isdigit(static_cast<unsigned char>(b[0]))) {
      throw std::invalid_argument(text);
    }
  } catch (const std::exception&) {
    throw Error("--shard '" + text +
                "': expected I/N, e.g. 2/8 (Slurm: --shard "
                "$SLURM_ARRAY_TASK_ID/8 with --array=1-8)");
  }
  if (s.count < 1 || s.index < 1 || s.index > s.count) {
    throw Error("--shard '" + text + "': I must be in [1, N] and N >= 1");
  }
  return s;
}

std::vector<std::string> shardStores(const SweepPlan& plan, const SweepShard& shard) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < plan.stores.size(); ++i) {
    if (static_cast<int>(i % shard.count) == shard.index - 1) out.push_back(plan.stores[i]);
  }
  return out;
}

std::string sweepStoreDir(const std::string& dir, const std::string& store) {
  return (fs::path(dir) / "stores" / store).string();
}

std::string sweepResultsPath(const std::string& dir, const std::string& combination) {
  return (fs::path(dir) / "results" / (combination + ".json")).string();
}

}  // namespace palpate::study
