#pragma once

// Shared helpers of the study tests: a small study file on the bundled YCB meshes (and the
// temporary folder of tests/common/temp_dir.h).

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "palpate/core/error.h"
#include "palpate/study/session_store.h"
#include "store_internal.h"
#include "temp_dir.h"

namespace palpate::study::testing {

using palpate::testing::TempDir;

// The message of the palpate::Error that `f` throws; "" when it throws none.
inline std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// White-box reads of a store in SQL (the library's private StoreSql; product code outside
// palpate_study uses the typed reads).
inline SqlTable sql(const SessionStore& store, const std::string& query) {
  return detail::StoreSql::query(store, query);
}

inline std::string ycb(const std::string& file) {
  return std::string(PALPATE_SAMPLES) + "/objects/ycb/" + file;
}

// 3 objects x 2 trials (the acceptance study); `extra` is appended to the top level.
inline std::string smallStudyYaml(int participants = 1, const std::string& extra = "",
                                  double latency_ms = 0.0) {
  std::string y =
      "palpate_study: 1\n"
      "title: Test study\n"
      "seed: 7\n"
      "backend: sim\n"
      "trials_per_object: 2\n"
      "conditions: [algorithm, random, top_ranked]\n"
      "backend_params:\n"
      "  fake_latency_ms: " +
      std::to_string(latency_ms) +
      "\n"
      "  fake_fault_rate: 0.1\n"
      "  fake_pool_size: 220\n"
      "  fake_cloud_points: 1500\n"
      "method:\n"
      "  selection: {n_per_pose: 3}\n"
      "objects:\n"
      "  - {name: mug, abbreviation: mug, mesh: " +
      ycb("025_mug.ply") +
      "}\n"
      "  - {name: box, abbreviation: box, mesh: " +
      ycb("003_cracker_box.ply") +
      "}\n"
      "  - {name: apple, abbreviation: ap, mesh: " +
      ycb("013_apple.ply") +
      "}\n"
      "participants:\n";
  for (int p = 0; p < participants; ++p) y += "  - id: P0" + std::to_string(p + 1) + "\n";
  return y + extra;
}

inline std::string writeFile(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

// The store's content without what legitimately differs between two runs of the same study:
// timestamps, session ids, the sessions table (one row per process run) and the study file's
// creation time.
inline std::string comparableDump(const SessionStore& store) {
  // time_ms: how long the pool took to compute, which no two runs share.
  return store.dump({"sessions"},
                    {"wall_time", "mono_ns", "session_id", "created_wall", "time_ms"});
}

// The first line where two long texts differ, with its number, for a failure message (gtest's
// own diff of two multi-megabyte strings needs memory quadratic in their lines).
inline std::string firstDifference(const std::string& a, const std::string& b) {
  std::size_t line = 1, start = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    if (a[i] != b[i]) {
      const auto end_a = a.find('\n', i), end_b = b.find('\n', i);
      return "first difference at line " + std::to_string(line) + ":\n< " +
             a.substr(start, std::min<std::size_t>(end_a - start, 300)) + "\n> " +
             b.substr(start, std::min<std::size_t>(end_b - start, 300));
    }
    if (a[i] == '\n') {
      ++line;
      start = i + 1;
    }
  }
  return a.size() == b.size() ? std::string("equal")
                              : "one text is a prefix of the other (" + std::to_string(a.size()) +
                                    " vs " + std::to_string(b.size()) + " bytes)";
}

}  // namespace palpate::study::testing
