#include "palpate/study/sweep_report.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"

namespace palpate::study {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Metric {
  const char* stem;
  const char* label;
  const char* interval;  // "interval" (bootstrap 95%), "se" (mean +- SE) or "" (none)
};
const Metric kMetrics[] = {
    {"normalized_informativeness", "Normalized informativeness (0 = chance, 1 = oracle)",
     "interval"},
    {"mean_entropy_bits", "Mean probe entropy (bits)", ""},
    {"cosine", "Cosine similarity to the participant's probes (mean +- SE)", "se"},
    {"position_error_m", "Table I position error (m)", ""},
    {"orientation_error_phi", "Table I orientation error phi (rad)", ""},
};

double num(const json& j) { return j.is_number() ? j.get<double>() : kNaN; }

// A metric's value and bar of one condition in one results file.
struct Value {
  double y = kNaN, lower = kNaN, upper = kNaN;
};
Value valueOf(const json& results, const std::string& cond, const Metric& m) {
  Value v;
  if (!results.contains("conditions") || !results["conditions"].contains(cond)) return v;
  const json& c = results["conditions"][cond];
  const std::string stem = m.stem;
  if (stem == "normalized_informativeness") {
    if (c["normalized"].is_object()) {
      v.y = num(c["normalized"]["mean"]);
      v.lower = num(c["normalized"]["lower"]);
      v.upper = num(c["normalized"]["upper"]);
    }
  } else if (stem == "cosine") {
    v.y = num(c["cosine"]["mean"]);
    const double se = num(c["cosine"]["se"]);
    v.lower = v.y - se;
    v.upper = v.y + se;
  } else {
    v.y = num(c[stem]);
  }
  return v;
}

std::string fmt(double v, int digits = 6) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string fixed3(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return std::string(buf) == "-0.000" ? "0.000" : buf;
}

std::string valueText(const json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

// The combinations' results (null where there is none) and why each missing one is missing.
struct Loaded {
  std::vector<json> results;
  std::vector<std::string> missing;
};

std::string progressOf(const std::string& dir, const SweepCombination& c) {
  const std::string store_dir = sweepStoreDir(dir, c.store);
  if (!SessionStore::exists(store_dir)) return "not run (no store stores/" + c.store + ")";
  try {
    StoreOptions so;
    so.read_only = true;
    SessionStore store(store_dir, so);
    std::size_t total = 0, finished = 0;
    for (const auto& t : store.trials()) {
      ++total;
      finished += t.status == TrialStatus::kDone || t.status == TrialStatus::kSkipped;
    }
    return "unfinished: store stores/" + c.store + " has " + std::to_string(finished) + " of " +
           std::to_string(total) + " trials finished; rerun its shard to continue it";
  } catch (const Error& e) {
    return std::string("store stores/" + c.store + " cannot be read: ") + e.what();
  }
}

Loaded loadResults(const std::string& dir, const SweepPlan& plan) {
  Loaded l;
  for (const SweepCombination& c : plan.combinations) {
    const std::string path = sweepResultsPath(dir, c.name);
    json r;
    if (fs::exists(path)) {
      r = readJsonFile(path, "sweep results");
      if (!r.value("trials", json::object()).value("finished", false)) r = nullptr;
    }
    if (r.is_null()) l.missing.push_back(c.name + ": " + progressOf(dir, c));
    l.results.push_back(r);
  }
  return l;
}

std::vector<std::string> conditionsOf(const Loaded& l) {
  std::vector<std::string> out;
  for (const json& r : l.results) {
    if (r.is_null()) continue;
    for (const auto& [c, v] : r["conditions"].items()) {
      if (std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
    }
  }
  // The study's order: algorithm first, then the controls (JSON objects are sorted by name).
  const std::vector<std::string> order{"algorithm", "random", "top_ranked"};
  std::stable_sort(out.begin(), out.end(), [&](const std::string& a, const std::string& b) {
    return std::find(order.begin(), order.end(), a) < std::find(order.begin(), order.end(), b);
  });
  return out;
}

const json* settingOf(const SweepCombination& c, const std::string& key) {
  for (const auto& [k, v] : c.settings) {
    if (k == key) return &v;
  }
  return nullptr;
}

// The value a combination gives `key`: its own setting, else the study's.
json effective(const SweepPlan& plan, const SweepCombination& c, std::size_t key_index) {
  const json* v = settingOf(c, plan.spec.keys[key_index].key);
  return v ? *v : plan.defaults[key_index].second;
}

// The values the other keys are held at in key k's plots.
std::vector<json> heldValues(const SweepPlan& plan, std::size_t k, std::string& caption) {
  std::vector<json> held;
  for (std::size_t i = 0; i < plan.spec.keys.size(); ++i) {
    const SweepKey& key = plan.spec.keys[i];
    const json& d = plan.defaults[i].second;
    const bool swept_default =
        plan.spec.one_at_a_time ||
        std::find(key.values.begin(), key.values.end(), d) != key.values.end();
    held.push_back(swept_default ? d : key.values.front());
    if (i == k) continue;
    caption += (caption.empty() ? "" : ", ") + key.key + " = " + valueText(held.back()) +
               (swept_default ? " (the study's)" : " (the study's value is not swept)");
  }
  return held;
}

SweepPlot plotOf(const SweepPlan& plan, const Loaded& l, const std::vector<std::string>& conds,
                 const Metric& m, std::size_t k) {
  SweepPlot p;
  p.metric = m.stem;
  p.metric_label = m.label;
  p.key = plan.spec.keys[k].key;
  std::vector<json> held = heldValues(plan, k, p.fixed);
  const SweepKey& key = plan.spec.keys[k];
  bool numeric = true;
  for (const json& v : key.values) numeric = numeric && v.is_number();
  for (std::size_t v = 0; v < key.values.size(); ++v) {
    p.x_labels.push_back(key.texts[v]);
    p.x.push_back(numeric ? key.values[v].get<double>() : static_cast<double>(v));
    if (key.values[v] == plan.defaults[k].second) p.default_index = static_cast<int>(v);
  }
  for (const std::string& cond : conds) {
    SweepPlotSeries s;
    s.condition = cond;
    for (std::size_t v = 0; v < key.values.size(); ++v) {
      held[k] = key.values[v];
      Value val;
      for (std::size_t c = 0; c < plan.combinations.size(); ++c) {
        bool match = !l.results[c].is_null();
        for (std::size_t i = 0; match && i < held.size(); ++i) {
          match = effective(plan, plan.combinations[c], i) == held[i];
        }
        if (match) val = valueOf(l.results[c], cond, m);
      }
      s.y.push_back(val.y);
      s.lower.push_back(val.lower);
      s.upper.push_back(val.upper);
    }
    p.series.push_back(s);
  }
  return p;
}

std::string csvOf(const SweepPlan& plan, const Loaded& l, const std::vector<std::string>& conds,
                  const Metric& m) {
  std::ostringstream os;
  os << "combination,default,finished";
  for (const SweepKey& k : plan.spec.keys) os << "," << csvField(k.key);
  const std::string bar = m.interval;
  for (const std::string& c : conds) {
    os << "," << c;
    if (!bar.empty()) os << "," << c << "_lower," << c << "_upper";
  }
  os << "\n";
  for (std::size_t i = 0; i < plan.combinations.size(); ++i) {
    const SweepCombination& combo = plan.combinations[i];
    os << csvField(combo.name) << "," << (combo.is_default ? 1 : 0) << ","
       << (l.results[i].is_null() ? 0 : 1);
    for (std::size_t k = 0; k < plan.spec.keys.size(); ++k) {
      os << "," << csvField(valueText(effective(plan, combo, k)));
    }
    for (const std::string& c : conds) {
      const Value v = l.results[i].is_null() ? Value{} : valueOf(l.results[i], c, m);
      os << "," << fmt(v.y);
      if (!bar.empty()) os << "," << fmt(v.lower) << "," << fmt(v.upper);
    }
    os << "\n";
  }
  return os.str();
}

std::string cellText(const Value& v, const Metric& m) {
  if (!std::isfinite(v.y)) return "-";
  const std::string bar = m.interval;
  if (bar == "interval") return fixed3(v.y) + " [" + fixed3(v.lower) + ", " + fixed3(v.upper) + "]";
  if (bar == "se" && std::isfinite(v.upper)) return fixed3(v.y) + " +- " + fixed3(v.upper - v.y);
  return fixed3(v.y);
}

std::string tableOf(const SweepPlan& plan, const Loaded& l, const std::vector<std::string>& conds,
                    const Metric& m) {
  std::ostringstream os;
  os << "| combination |";
  for (const SweepKey& k : plan.spec.keys) os << " " << k.key << " |";
  for (const std::string& c : conds) os << " " << c << " |";
  os << "\n|---|";
  for (std::size_t k = 0; k < plan.spec.keys.size() + conds.size(); ++k) os << "---:|";
  os << "\n";
  for (std::size_t i = 0; i < plan.combinations.size(); ++i) {
    const SweepCombination& combo = plan.combinations[i];
    os << "| " << combo.name << (combo.is_default ? " (study)" : "") << " |";
    for (std::size_t k = 0; k < plan.spec.keys.size(); ++k) {
      os << " " << valueText(effective(plan, combo, k)) << " |";
    }
    for (const std::string& c : conds) {
      os << " "
         << (l.results[i].is_null() ? std::string("missing")
                                    : cellText(valueOf(l.results[i], c, m), m))
         << " |";
    }
    os << "\n";
  }
  return os.str();
}

// "below 0", "above 0" or "includes 0" for an interval; the sign of a mean.
std::string intervalClass(const Value& v) {
  if (!(std::isfinite(v.lower) && std::isfinite(v.upper))) return "no interval";
  if (v.upper < 0) return "below 0";
  if (v.lower > 0) return "above 0";
  return "includes 0";
}
std::string signOf(double y) {
  return !std::isfinite(y) ? "none" : y < 0 ? "negative" : y > 0 ? "positive" : "zero";
}

// One sentence per condition: at the study's settings, then whether the sign of its mean and the
// position of its interval against 0 stay across every finished combination.
std::string sentenceOf(const SweepPlan& plan, const Loaded& l, const std::string& cond) {
  const Metric& m = kMetrics[0];
  // The reference: the study's own combination when it finished, else the first that did.
  int ref = -1;
  for (std::size_t i = 0; i < plan.combinations.size(); ++i) {
    if (l.results[i].is_null() || !std::isfinite(valueOf(l.results[i], cond, m).y)) continue;
    if (ref < 0 || (plan.combinations[i].is_default && !plan.combinations[ref].is_default)) {
      ref = static_cast<int>(i);
    }
  }
  if (ref < 0) {
    return "- **" + cond +
           "**: no finished combination has a normalized informativeness (it "
           "needs trials of the scripted:oracle participant).";
  }
  const Value r = valueOf(l.results[ref], cond, m);
  std::vector<std::string> sign_changes, interval_changes;
  std::size_t compared = 0;
  for (std::size_t i = 0; i < plan.combinations.size(); ++i) {
    if (l.results[i].is_null()) continue;
    const Value v = valueOf(l.results[i], cond, m);
    if (!std::isfinite(v.y)) continue;
    ++compared;
    if (signOf(v.y) != signOf(r.y)) sign_changes.push_back(plan.combinations[i].name);
    if (intervalClass(v) != intervalClass(r)) interval_changes.push_back(plan.combinations[i].name);
  }
  auto list = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  };
  std::ostringstream os;
  os << "- **" << cond << "**: "
     << (plan.combinations[ref].is_default ? "at the study's settings"
                                           : "at " + plan.combinations[ref].name)
     << " " << cellText(r, m) << " (" << signOf(r.y) << ", interval " << intervalClass(r) << "). ";
  if (sign_changes.empty() && interval_changes.empty()) {
    os << "Across all " << compared << " finished combinations its sign and its interval's side of "
       << "0 do not change: the conclusion holds.";
  } else {
    os << "Across the " << compared << " finished combinations its sign "
       << (sign_changes.empty() ? "does not change"
                                : "changes in " + std::to_string(sign_changes.size()) + " (" +
                                      list(sign_changes) + ")")
       << " and its interval "
       << (interval_changes.empty() ? "stays " + intervalClass(r)
                                    : "moves in " + std::to_string(interval_changes.size()) + " (" +
                                          list(interval_changes) + ")")
       << ": the conclusion does not hold everywhere.";
  }
  return os.str();
}

void writeText(const fs::path& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  if (!f)
    throw Error("cannot write '" + path.string() + "'; check that the --out folder is writable");
}

}  // namespace

SweepReport writeSweepReport(const std::string& dir, const std::string& out) {
  const fs::path plan_path = fs::path(dir) / "sweep.json";
  if (!fs::exists(plan_path)) {
    throw Error("'" + dir +
                "' is not a sweep folder (no sweep.json); give the --out folder of "
                "'palpate study sweep'");
  }
  const SweepPlan plan = sweepPlanFromJson(readJsonFile(plan_path.string(), "sweep plan"));
  const Loaded l = loadResults(dir, plan);
  const std::vector<std::string> conds = conditionsOf(l);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw Error("cannot create '" + out + "': " + ec.message());
  SweepReport rep;
  rep.combinations = plan.combinations.size();
  rep.finished = rep.combinations - l.missing.size();
  rep.missing = l.missing;
  std::ostringstream md;
  md << "# Sweep of " << fs::path(plan.study_path).filename().string() << "\n\n"
     << (plan.spec.one_at_a_time ? "One key at a time" : "Every combination") << ": "
     << rep.combinations << " combination(s), " << rep.finished << " finished, "
     << plan.stores.size() << " study store(s) probed (analysis keys are recomputed from the "
     << "probes of their store). \"(study)\" marks the study's own settings.\n\n"
     << "| key | values | the study's value | recomputed (analysis) |\n|---|---|---|---|\n";
  for (std::size_t k = 0; k < plan.spec.keys.size(); ++k) {
    const SweepKey& key = plan.spec.keys[k];
    std::string values;
    for (const auto& t : key.texts) values += (values.empty() ? "" : ", ") + t;
    md << "| " << key.key << " | " << values << " | " << valueText(plan.defaults[k].second) << " | "
       << (key.analysis ? "yes" : "no") << " |\n";
  }
  md << "\n## Does each condition's conclusion hold?\n\n";
  for (const std::string& c : conds) md << sentenceOf(plan, l, c) << "\n";
  md << "\n## Missing or unfinished combinations\n\n";
  if (l.missing.empty()) md << "None.\n";
  for (const std::string& s : l.missing) md << "- " << s << "\n";
  for (const Metric& m : kMetrics) {
    md << "\n## " << m.label << "\n\n"
       << tableOf(plan, l, conds, m) << "\n(" << m.stem << ".csv)\n";
    writeText(fs::path(out) / (std::string(m.stem) + ".csv"), csvOf(plan, l, conds, m));
    rep.files.push_back(std::string(m.stem) + ".csv");
    for (std::size_t k = 0; k < plan.spec.keys.size(); ++k) {
      rep.plots.push_back(plotOf(plan, l, conds, m, k));
    }
  }
  writeText(fs::path(out) / "sweep_report.md", md.str());
  rep.files.push_back("sweep_report.md");
  return rep;
}

}  // namespace palpate::study
