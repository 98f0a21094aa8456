// A probe record as a probe file and a probe file as an observation (hardware/probe.h): the one
// probe-file layout is core's (file_formats.h); the tactile model that turns frames into contact
// points is this layer's (tactile.h).

#include <nlohmann/json.hpp>

#include "palpate/core/error.h"
#include "palpate/hardware/probe.h"

namespace palpate::hw {

namespace {

using nlohmann::json;

json deviceDetail(const ProbeRecord& r) {
  json pads = json::array();
  for (int k = 0; k < 2; ++k) {
    const PadTrace& pad = r.pads[k];
    json contacts = json::array();
    for (const ContactPoint& c : pad.contacts) {
      contacts.push_back({{"row", c.row},
                          {"col", c.col},
                          {"pressure_kpa", c.pressure_kpa},
                          {"compression_m", c.compression},
                          {"pad_m", vectorJson(c.pad)},
                          {"base_m", vectorJson(c.base)},
                          {"world_m", vectorJson(Eigen::Vector3d(r.world_from_base * c.base))}});
    }
    pads.push_back({{"finger", k},
                    {"base_from_pad", matrixJson(pad.base_from_pad)},
                    {"world_from_pad", matrixJson(r.world_from_base * pad.base_from_pad)},
                    {"max_pressure_kpa", pad.mean.kpa.empty() ? 0.0 : pad.mean.max()},
                    {"contacts", contacts}});
  }
  json timings = json::array();
  for (const StepTiming& t : r.timings) {
    timings.push_back(
        {{"step", toString(t.step)}, {"start_ms", t.start_ms}, {"duration_ms", t.duration_ms}});
  }
  json d = {{"outcome", toString(r.outcome)},
            {"contact_by_gripper", r.contact_by_gripper},
            {"contact_by_pressure", r.contact_by_pressure},
            {"contact_width_m", r.contact_width},
            {"world_from_tcp", matrixJson(r.world_from_tcp)},
            {"world_from_base", matrixJson(r.world_from_base)},
            {"timings_ms", timings},
            {"total_ms", r.total_ms},
            {"pads", pads}};
  if (r.outcome == ProbeOutcome::kFault) {
    d["fault"] = {{"code", toString(r.fault.code)}, {"step", toString(r.fault_step)}};
  }
  return d;
}

}  // namespace

ProbeFile probeFileOf(const ProbeRecord& record, const std::string& trial_id) {
  ProbeFile f;
  f.trial_id = trial_id;
  f.observation = record.observation;
  f.observation.pads = {};  // derived from the frames by every reader (observationOf)
  for (int k = 0; k < 2; ++k) {
    for (const PressureFrame& in : record.pads[k].frames) {
      PALPATE_CHECK(in.kpa.size() == static_cast<std::size_t>(in.rows) * in.cols,
                    "pressure frame of pad " + std::to_string(k) + " has the wrong size");
      PadFrame out;
      out.t_s = toSeconds(in.stamp.time_since_epoch());
      out.pressure_kpa.resize(in.rows, in.cols);
      for (int r = 0; r < in.rows; ++r) {
        for (int c = 0; c < in.cols; ++c) out.pressure_kpa(r, c) = in.at(r, c);
      }
      f.frames[k].push_back(std::move(out));
    }
  }
  f.device = deviceDetail(record);
  return f;
}

ProbeObservation observationOf(const ProbeFile& file, const ProbeParams& params) {
  ProbeObservation o = file.observation;
  const PadGeometry geometry;
  for (int k = 0; k < 2; ++k) {
    o.pads[k] = PadObservation{};
    if (file.frames[k].empty()) continue;  // a fault before the squeeze: nothing recorded
    std::vector<PressureFrame> frames;
    for (const PadFrame& in : file.frames[k]) {
      PressureFrame pf;
      pf.pad = k;
      pf.rows = geometry.rows;
      pf.cols = geometry.cols;
      pf.kpa.resize(static_cast<std::size_t>(geometry.taxels()));
      for (int row = 0; row < geometry.rows; ++row) {
        for (int col = 0; col < geometry.cols; ++col) {
          pf.kpa[static_cast<std::size_t>(row * geometry.cols + col)] = in.pressure_kpa(row, col);
        }
      }
      frames.push_back(std::move(pf));
    }
    const PressureFrame mean = meanPressure(frames);
    for (int row = 0; row < geometry.rows; ++row) {
      for (int col = 0; col < geometry.cols; ++col) {
        o.pads[k].pressure_kpa(row, col) = mean.at(row, col);
      }
    }
    for (const ContactPoint& cp : contactPoints(mean, Pose::Identity(), geometry, params.foam,
                                                params.contact_threshold_kpa)) {
      o.pads[k].contact_points.push_back(cp.pad);
    }
  }
  return o;
}

}  // namespace palpate::hw
