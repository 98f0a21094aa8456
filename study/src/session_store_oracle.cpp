// Session store: the oracle participant's own probes of a trial's whole pool (schema 3,
// table oracle_probes; schema 4 adds what the pads recorded), kept apart from the conditions'
// probes; each row checksummed.

#include <cmath>
#include <limits>

#include <SQLiteCpp/SQLiteCpp.h>

#include "palpate/core/error.h"
#include "palpate/study/session_store.h"
#include "store_internal.h"
#include "study_util.h"

namespace palpate::study {

namespace {

// FNV-1a 64 over everything an oracle row records, in column order (as the probes' checksum).
std::string oracleChecksum(const OracleProbe& p) {
  std::uint64_t h = detail::fnv1a64(&p.grasp_id, sizeof p.grasp_id);
  const unsigned char ok_byte = p.ok ? 1 : 0;
  h = detail::fnv1a64(&ok_byte, 1, h);
  h = detail::fnv1a64Sized(p.fault, h);
  h = detail::fnv1a64Real(p.entropy_bits, h);
  h = detail::fnv1a64Real(p.pad_entropy_bits[0], h);
  h = detail::fnv1a64Real(p.pad_entropy_bits[1], h);
  for (const int t : p.contact_taxels) h = detail::fnv1a64(&t, sizeof t, h);
  h = detail::fnv1a64Real(p.contact_area_m2, h);
  return detail::hex64(h);
}

// Columns 13-19: what the pads recorded (schema 4), NULL when not given; its checksum is the
// probes table's over the same values.
void bindObservation(SQLite::Statement& s, const ProbeResult* o, int grasp_id) {
  if (!o) {
    s.bind(13, std::string());
    for (int k = 14; k <= 18; ++k) s.bind(k);
    s.bind(19, std::string());
    return;
  }
  PALPATE_CHECK(o->grasp_id == grasp_id,
                "oracle observation of grasp " << o->grasp_id << " stored as grasp " << grasp_id);
  const std::string p0 = detail::matrixBlob(o->pads[0].pressure_kpa);
  const std::string p1 = detail::matrixBlob(o->pads[1].pressure_kpa);
  const std::string c0 = detail::pointsBlob(o->pads[0].contact_points);
  const std::string c1 = detail::pointsBlob(o->pads[1].contact_points);
  s.bind(13, o->fault_step);
  detail::bindReal(s, 14, o->width_m);
  s.bind(15, p0.data(), static_cast<int>(p0.size()));
  s.bind(16, p1.data(), static_cast<int>(p1.size()));
  s.bind(17, c0.data(), static_cast<int>(c0.size()));
  s.bind(18, c1.data(), static_cast<int>(c1.size()));
  s.bind(19, detail::probeChecksum(grasp_id, o->ok, o->fault, o->fault_step, o->width_m,
                                   {&p0, &p1, &c0, &c1}));
}

}  // namespace

void SessionStore::commitOracleProbes(std::int64_t trial_id, const std::vector<OracleProbe>& probes,
                                      const std::vector<ProbeResult>& observations) {
  const auto pool_id = currentPoolId(trial_id);
  PALPATE_CHECK(pool_id.has_value(), "oracle probes without a pool");
  PALPATE_CHECK(observations.empty() || observations.size() == probes.size(),
                "oracle probes: " << observations.size() << " observations for " << probes.size()
                                  << " figures");
  detail::inTransaction(*db_, databasePath(dir_), "recording the oracle's probes", [&] {
    SQLite::Statement s(*db_,
                        "INSERT INTO oracle_probes(trial_id, pool_id, grasp_id, ok, fault, "
                        "entropy_bits, pad0_entropy_bits, pad1_entropy_bits, "
                        "pad0_contact_taxels, pad1_contact_taxels, contact_area_m2, "
                        "checksum_fnv1a64, fault_step, width_m, pad0_pressure_kpa, "
                        "pad1_pressure_kpa, pad0_contacts, pad1_contacts, probe_checksum_fnv1a64) "
                        "VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    for (std::size_t i = 0; i < probes.size(); ++i) {
      const OracleProbe& p = probes[i];
      s.bind(1, static_cast<std::int64_t>(trial_id));
      s.bind(2, static_cast<std::int64_t>(*pool_id));
      s.bind(3, p.grasp_id);
      s.bind(4, p.ok ? 1 : 0);
      s.bind(5, p.fault);
      detail::bindReal(s, 6, p.entropy_bits);
      detail::bindReal(s, 7, p.pad_entropy_bits[0]);
      detail::bindReal(s, 8, p.pad_entropy_bits[1]);
      s.bind(9, p.contact_taxels[0]);
      s.bind(10, p.contact_taxels[1]);
      s.bind(11, p.contact_area_m2);
      s.bind(12, oracleChecksum(p));
      bindObservation(s, observations.empty() ? nullptr : &observations[i], p.grasp_id);
      s.exec();
      s.reset();
    }
  });
}

std::vector<OracleProbe> SessionStore::oracleProbes(std::int64_t trial_id) const {
  std::vector<OracleProbe> out;
  const auto pool_id = currentPoolId(trial_id);
  if (!pool_id || schema_ < 3) return out;  // a read-only schema 2 store has no oracle probes
  SQLite::Statement s(
      *db_,
      "SELECT grasp_id, ok, fault, entropy_bits, pad0_entropy_bits, "
      "pad1_entropy_bits, pad0_contact_taxels, pad1_contact_taxels, "
      "contact_area_m2, checksum_fnv1a64 FROM oracle_probes WHERE pool_id = ? ORDER BY grasp_id");
  s.bind(1, static_cast<std::int64_t>(*pool_id));
  while (s.executeStep()) {
    OracleProbe p;
    p.grasp_id = s.getColumn(0).getInt();
    p.ok = s.getColumn(1).getInt() != 0;
    p.fault = s.getColumn(2).getString();
    p.entropy_bits = detail::realOrNaN(s.getColumn(3));
    p.pad_entropy_bits = {detail::realOrNaN(s.getColumn(4)), detail::realOrNaN(s.getColumn(5))};
    p.contact_taxels = {s.getColumn(6).getInt(), s.getColumn(7).getInt()};
    p.contact_area_m2 = s.getColumn(8).getDouble();
    const std::string stored = s.getColumn(9).getString(), sum = oracleChecksum(p);
    if (sum != stored) {
      throw Error("study database '" + databasePath(dir_) +
                  "': the oracle's stored probe of grasp " + std::to_string(p.grasp_id) +
                  " in trial " + std::to_string(trial_id) + " does not match its checksum (" + sum +
                  " vs " + stored +
                  " recorded): the row was changed or damaged. Restore the store from a backup; "
                  "do not write to it");
    }
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<ProbeResult> SessionStore::oracleObservations(std::int64_t trial_id) const {
  std::vector<ProbeResult> out;
  const auto pool_id = currentPoolId(trial_id);
  if (!pool_id || schema_ < 3) return out;
  if (schema_ < 4) {
    const std::int64_t n = db_->execAndGet("SELECT COUNT(*) FROM oracle_probes WHERE pool_id = " +
                                           std::to_string(*pool_id))
                               .getInt64();
    if (n == 0) return out;
  }
  SQLite::Statement s(*db_, std::string("SELECT grasp_id, ok, fault, ") +
                                (schema_ >= 4 ? "fault_step, width_m, pad0_pressure_kpa, "
                                                "pad1_pressure_kpa, pad0_contacts, pad1_contacts, "
                                                "probe_checksum_fnv1a64"
                                              : "'', NULL, NULL, NULL, NULL, NULL, ''") +
                                " FROM oracle_probes WHERE pool_id = ? ORDER BY grasp_id");
  s.bind(1, static_cast<std::int64_t>(*pool_id));
  while (s.executeStep()) {
    const int grasp = s.getColumn(0).getInt();
    if (s.getColumn(5).isNull()) {
      throw Error("study store '" + dir_ + "': the oracle's probe of grasp " +
                  std::to_string(grasp) + " in trial " + std::to_string(trial_id) +
                  " was stored without its pad records (written before schema 4), so its "
                  "figures cannot be re-measured with other analysis settings; run the study "
                  "again with this palpate to vary analysis keys");
    }
    const std::string b0 = detail::columnBytes(s.getColumn(5)),
                      b1 = detail::columnBytes(s.getColumn(6)),
                      b2 = detail::columnBytes(s.getColumn(7)),
                      b3 = detail::columnBytes(s.getColumn(8));
    ProbeResult p;
    p.grasp_id = grasp;
    p.ok = s.getColumn(1).getInt() != 0;
    p.fault = s.getColumn(2).getString();
    p.fault_step = s.getColumn(3).getString();
    p.width_m = detail::realOrNaN(s.getColumn(4));
    const std::string sum =
        detail::probeChecksum(grasp, p.ok, p.fault, p.fault_step, p.width_m, {&b0, &b1, &b2, &b3});
    if (sum != s.getColumn(9).getString()) {
      throw Error("study database '" + databasePath(dir_) +
                  "': the oracle's recorded probe of grasp " + std::to_string(grasp) +
                  " in trial " + std::to_string(trial_id) +
                  " does not match its checksum: the row was changed or damaged. Restore the "
                  "store from a backup; do not write to it");
    }
    p.pads[0].pressure_kpa = detail::blobMatrix(s.getColumn(5));
    p.pads[1].pressure_kpa = detail::blobMatrix(s.getColumn(6));
    p.pads[0].contact_points = detail::blobPoints(s.getColumn(7));
    p.pads[1].contact_points = detail::blobPoints(s.getColumn(8));
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace palpate::study
