// The schedule a study file implies: each participant's object order (counterbalancing) and the
// seeds and object poses derived from the study's seed (docs/study.md "Counterbalancing").

#include <algorithm>
#include <cmath>
#include <random>

#include "palpate/core/error.h"
#include "palpate/study/study_definition.h"

namespace palpate::study {

std::vector<int> balancedLatinSquareRow(int n, int row) {
  PALPATE_CHECK(n > 0 && row >= 0, "balancedLatinSquareRow(" << n << ", " << row << ")");
  std::vector<int> base(n);
  // 0, 1, n-1, 2, n-2, ...: consecutive differences take every value mod n once (Williams).
  int lo = 1, hi = n - 1;
  base[0] = 0;
  for (int i = 1; i < n; ++i) base[i] = (i % 2 == 1) ? lo++ : hi--;
  const int period = (n % 2 == 0) ? n : 2 * n;
  const int r = row % period;
  std::vector<int> out(n);
  for (int i = 0; i < n; ++i) out[i] = (base[i] + r) % n;
  if (n % 2 == 1 && r >= n) {
    for (int i = 0; i < n; ++i) out[i] = (base[i] + (r - n)) % n;
    std::reverse(out.begin(), out.end());
  }
  return out;
}

std::vector<int> objectOrder(const StudyDefinition& def, int participant_index) {
  const int n = static_cast<int>(def.objects.size());
  const ParticipantSpec& p = def.participants.at(participant_index);
  if (!p.object_order.empty()) {
    std::vector<int> out;
    for (const auto& name : p.object_order) {
      for (int i = 0; i < n; ++i) {
        if (def.objects[i].name == name) out.push_back(i);
      }
    }
    return out;
  }
  if (def.counterbalance == Counterbalance::kNone) {
    std::vector<int> out(n);
    for (int i = 0; i < n; ++i) out[i] = i;
    return out;
  }
  return balancedLatinSquareRow(n, participant_index);
}

std::uint64_t deriveSeed(std::uint64_t seed, std::initializer_list<std::uint64_t> parts) {
  auto mix = [](std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  std::uint64_t h = mix(seed);
  for (std::uint64_t p : parts) h = mix(h ^ mix(p + 0x632be59bd9b4e019ULL));
  return h;
}

Pose objectPose(const StudyDefinition& def, int object_index, int trial_index) {
  std::mt19937_64 rng(deriveSeed(def.seed, {1, static_cast<std::uint64_t>(object_index),
                                            static_cast<std::uint64_t>(trial_index)}));
  // Uniform in [-1, 1) from the raw 64-bit output, so the pose is the same on every standard
  // library (std::uniform_real_distribution is implementation-defined).
  auto unit = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-52 - 1.0; };
  const double dx = unit() * def.pose.x_range_m;
  const double dy = unit() * def.pose.y_range_m;
  const double yaw = unit() * def.pose.yaw_range_deg * M_PI / 180.0;
  Pose pose = Pose::Identity();
  pose.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = def.pose.table_centre_m + Eigen::Vector3d(dx, dy, 0.0);
  return pose;
}

}  // namespace palpate::study
