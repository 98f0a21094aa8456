#pragma once

// The study file's `analysis` section (docs/method.md "Metrics", docs/analysis.md "Sweeps"): the
// settings that only change how stored probes are measured, never what is probed: the GLCM of
// the entropy (eq. 5-6: grey levels, distance and angle of the pixel pairs) and the VFH
// descriptor of the cosine (eq. 4). Every key is optional; the defaults are core's (the paper's
// d = 1, theta = 0, Palpate's 8 levels; the descriptor's 20 x 20 grid seen from 0.1 m), so a
// study without the section measures as before. A sweep varies these keys without re-probing:
// they are recomputed from the probes of one run (study/include/palpate/study/sweep.h).
//
//   analysis:
//     glcm:        {levels: 8, distance: 1, angle_deg: 0, symmetric: false}
//     descriptor:  {grid_x: 20, grid_y: 20, viewpoint_height_m: 0.1, min_contact_points: 1,
//                   sample_contact_bounds: false}

#include <nlohmann/json.hpp>

#include "palpate/core/glcm.h"
#include "palpate/core/tactile_descriptor.h"

namespace palpate::study {

struct AnalysisSettings {
  GlcmParams glcm;         // dx, dy from distance and angle (glcmOffset)
  int glcm_distance = 1;   // taxels, [1, 9] (the pad is 10 x 18)
  int glcm_angle_deg = 0;  // 0, 45, 90 or 135 (the paper's theta)
  TactileDescriptorParams descriptor;
};

// (dx, dy) of distance d and angle theta as image offsets: theta = 0 is the right neighbour
// (d, 0), 90 the one above (0, -d), 45 (d, -d), 135 (-d, -d).
void setGlcmOffset(GlcmParams& glcm, int distance, int angle_deg);

// The section as written (a JSON object of sections glcm and descriptor). Throws palpate::Error
// naming `analysis.<section>.<key>`, the value and the allowed range for an unknown section or
// key, a wrong type or a value out of range.
AnalysisSettings analysisSettingsFromJson(const nlohmann::json& section);

// Every key with its value (the defaults filled in): what a sweep's results record.
nlohmann::json analysisSettingsJson(const AnalysisSettings& settings);

}  // namespace palpate::study
