// Session store: the oracle participant's own probes of a trial's whole pool (schema 3,
// table oracle_probes), kept apart from the conditions' probes; each row checksummed.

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

}  // namespace

void SessionStore::commitOracleProbes(std::int64_t trial_id,
                                      const std::vector<OracleProbe>& probes) {
  const auto pool_id = currentPoolId(trial_id);
  PALPATE_CHECK(pool_id.has_value(), "oracle probes without a pool");
  detail::inTransaction(*db_, databasePath(dir_), "recording the oracle's probes", [&] {
    SQLite::Statement s(*db_,
                        "INSERT INTO oracle_probes(trial_id, pool_id, grasp_id, ok, fault, "
                        "entropy_bits, pad0_entropy_bits, pad1_entropy_bits, "
                        "pad0_contact_taxels, pad1_contact_taxels, contact_area_m2, "
                        "checksum_fnv1a64) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    for (const OracleProbe& p : probes) {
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

}  // namespace palpate::study
