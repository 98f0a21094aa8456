#pragma once

// Private helpers shared by the session store's source files.

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include <nlohmann/json.hpp>

#include "palpate/core/types.h"
#include "palpate/study/session_store.h"

namespace SQLite {
class Column;
class Database;
class Exception;
class Statement;
}  // namespace SQLite

namespace palpate::study::detail {

// SQL reads of a store for palpate_study's exports, analysis and report (and its white-box tests);
// nothing outside the library sends SQL text to the store.
struct StoreSql {
  static SqlTable query(const SessionStore& store, const std::string& sql);
};

// The cells of a StoreSql::query row: a REAL (an INTEGER read as one), NaN for NULL (missing);
// an INTEGER, `if_null` for NULL; TEXT, "" for NULL.
inline double sqlReal(const SqlValue& v) {
  if (std::holds_alternative<double>(v)) return std::get<double>(v);
  if (std::holds_alternative<std::int64_t>(v)) {
    return static_cast<double>(std::get<std::int64_t>(v));
  }
  return std::numeric_limits<double>::quiet_NaN();
}
inline std::int64_t sqlInteger(const SqlValue& v, std::int64_t if_null) {
  return std::holds_alternative<std::int64_t>(v) ? std::get<std::int64_t>(v) : if_null;
}
inline std::string sqlText(const SqlValue& v) {
  return std::holds_alternative<std::string>(v) ? std::get<std::string>(v) : std::string();
}

// Turns a SQLite failure into a palpate::Error that says what happened in words (locked, full,
// read-only, corrupt) and what to do.
[[noreturn]] void rethrowSqlite(const SQLite::Exception& e, const std::string& path,
                                const std::string& doing);

// A failed checkpoint (SessionStore::checkpoint) comes after the trial's commit: the trial is
// recorded, in the WAL journal. The message says so (rethrowSqlite's "this step was not written"
// would contradict `study status`) and what to do.
[[noreturn]] void rethrowCheckpointFailure(const SQLite::Exception& e, const std::string& path);

// Runs `body` in one IMMEDIATE transaction and commits; a SQLite failure becomes rethrowSqlite's
// error ("... while <doing>").
void inTransaction(SQLite::Database& db, const std::string& path, const std::string& doing,
                   const std::function<void()>& body);

// NaN (a missing value) is stored as NULL and read back as NaN.
void bindReal(SQLite::Statement& s, int index, double v);
double realOrNaN(const SQLite::Column& c);

// A probe's pads as stored: a pressure image as row-major doubles (throws for a wrong size),
// contact points as x, y, z doubles; a column's bytes; the FNV-1a 64 checksum of a probe row
// over its values in column order (session_store_steps.cpp).
std::string matrixBlob(const Eigen::MatrixXd& m);
Eigen::MatrixXd blobMatrix(const SQLite::Column& c);
std::string pointsBlob(const std::vector<Eigen::Vector3d>& points);
std::vector<Eigen::Vector3d> blobPoints(const SQLite::Column& c);
std::string columnBytes(const SQLite::Column& c);
std::string probeChecksum(int grasp_id, bool ok, const std::string& fault,
                          const std::string& fault_step, double width_m,
                          const std::array<const std::string*, 4>& blobs);

Pose poseFromJson(const nlohmann::json& j);  // 16 numbers, row-major
nlohmann::json poseToJson(const Pose& pose);

}  // namespace palpate::study::detail
