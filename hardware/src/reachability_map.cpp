#include "palpate/hardware/reachability_map.h"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <limits>
#include <map>
#include <mutex>
#include <random>
#include <sstream>

#include <Eigen/Geometry>

#include "palpate/core/error.h"
#include "palpate/core/safe_files.h"

namespace palpate::hw {
namespace {

constexpr std::uint32_t kFormatVersion = 1;
constexpr char kMagic[8] = {'P', 'A', 'L', 'P', 'R', 'M', 'A', 'P'};
constexpr int kFaces = 6;
constexpr std::size_t kChunk = 1 << 15;  // samples per RNG stream (fixed: the map's identity)

// FNV-1a, 64 bit: the cache key and the file's checksum.
struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void add(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  }
  template <typename T>
  void value(const T& v) {
    add(&v, sizeof v);
  }
};

bool continuous(double lower, double upper) {
  return !std::isfinite(lower) || !std::isfinite(upper);
}

// Approach directions: a cube map with n x n equal-angle bins per face.
int faceOf(const Eigen::Vector3d& a, double* u, double* v) {
  int axis = 0;
  if (std::abs(a.y()) > std::abs(a[axis])) axis = 1;
  if (std::abs(a.z()) > std::abs(a[axis])) axis = 2;
  const double m = std::abs(a[axis]);
  *u = a[(axis + 1) % 3] / m;
  *v = a[(axis + 2) % 3] / m;
  return 2 * axis + (a[axis] < 0 ? 1 : 0);
}

int directionBin(const Eigen::Vector3d& a, int n) {
  double u = 0, v = 0;
  const int face = faceOf(a, &u, &v);
  auto index = [n](double t) {
    const int i = static_cast<int>(std::floor((std::atan(t) / (M_PI / 4) + 1.0) * 0.5 * n));
    return std::clamp(i, 0, n - 1);
  };
  return (face * n + index(u)) * n + index(v);
}

Eigen::Vector3d directionCentre(int bin, int n) {
  const int iv = bin % n, iu = (bin / n) % n, face = bin / (n * n);
  auto t = [n](int i) { return std::tan(((i + 0.5) / n * 2.0 - 1.0) * (M_PI / 4)); };
  const int axis = face / 2;
  Eigen::Vector3d a;
  a[axis] = face % 2 ? -1.0 : 1.0;
  a[(axis + 1) % 3] = t(iu);
  a[(axis + 2) % 3] = t(iv);
  return a.normalized();
}

// A base-frame TCP pose in the map's coordinates: distance from the base z axis, height,
// azimuth, and the approach turned by -azimuth about z.
struct Local {
  double r, z, azimuth;
  Eigen::Vector3d approach;
};

Local toLocal(const Pose& base_from_tcp) {
  const Eigen::Vector3d p = base_from_tcp.translation();
  const Eigen::Vector3d a = base_from_tcp.linear().col(0);
  Local l;
  l.r = std::hypot(p.x(), p.y());
  l.z = p.z();
  l.azimuth = std::atan2(p.y(), p.x());
  const double c = std::cos(l.azimuth), s = std::sin(l.azimuth);
  l.approach = Eigen::Vector3d(c * a.x() + s * a.y(), -s * a.x() + c * a.y(), a.z());
  return l;
}

// How q1 turns the TCP about the base z axis: +1 when q1 += d turns it by +d.
int j1Sign(const Gen3Kinematics& kin) {
  JointVector q = Gen3Kinematics::home();
  q[0] = 0.0;
  const Pose a = kin.baseFromTcp(q);
  q[0] = 0.3;
  const Pose b = kin.baseFromTcp(q);
  const double d = std::remainder(toLocal(b).azimuth - toLocal(a).azimuth, 2 * M_PI);
  if (std::abs(std::abs(d) - 0.3) > 1e-6) {
    throw InternalError("ReachabilityMap: J1 does not turn the arm about the base z axis");
  }
  return d > 0 ? 1 : -1;
}

template <typename T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

struct Reader {
  const std::string& buf;
  std::size_t at = 0;
  template <typename T>
  bool get(T* v) {
    if (buf.size() - at < sizeof(T)) return false;
    std::memcpy(v, buf.data() + at, sizeof(T));
    at += sizeof(T);
    return true;
  }
  bool bytes(void* out, std::size_t n) {
    if (buf.size() - at < n) return false;
    std::memcpy(out, buf.data() + at, n);
    at += n;
    return true;
  }
};

// The fields save() writes before the bins: magic, version, key, cell, divisions, neighbourhood,
// samples, seed, z0, nr, nz, J1 sign, bin words.
constexpr std::size_t kHeaderBytes = sizeof kMagic + 4 + 8 + 8 + 4 + 8 + 8 + 8 + 8 + 4 + 4 + 4 + 8;

// The size (bytes) a cache file must have by its header; 0 when the header is cut short or its
// grid is impossible. It bounds what load() reads.
std::uint64_t sizeFromHeader(const std::string& head) {
  if (head.size() < kHeaderBytes) return 0;
  std::int32_t divisions = 0, nr = 0, nz = 0;
  std::memcpy(&divisions, head.data() + sizeof kMagic + 4 + 8 + 8, sizeof divisions);
  std::memcpy(&nr, head.data() + kHeaderBytes - 8 - 12, sizeof nr);
  std::memcpy(&nz, head.data() + kHeaderBytes - 8 - 8, sizeof nz);
  if (divisions <= 0 || divisions > 1000 || nr <= 0 || nz <= 0 || nr > 100000 || nz > 100000) {
    return 0;
  }
  const std::uint64_t cells = static_cast<std::uint64_t>(nr) * static_cast<std::uint64_t>(nz);
  const std::uint64_t n = static_cast<std::uint64_t>(divisions);
  const std::uint64_t words = (cells * kFaces * n * n + 63) / 64;
  const std::uint64_t floats = cells * kFaces * kGen3Joints;
  return kHeaderBytes + words * 8 + 8 + floats * 4 + 8;
}

double msSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

void ReachabilityMapParams::validate() const {
  auto bad = [](const std::string& what) { throw Error("ReachabilityMapParams." + what); };
  if (!(cell >= 0.005 && cell <= 0.2)) bad("cell must be in [0.005, 0.2] m");
  if (direction_divisions < 1 || direction_divisions > 32) bad("direction_divisions: [1, 32]");
  if (!(direction_neighbourhood >= 0 && direction_neighbourhood <= 64)) {
    bad("direction_neighbourhood must be in [0, 64] bin widths");
  }
  if (samples == 0) bad("samples must be > 0");
  if (threads < 0) bad("threads must be >= 0 (0 = OpenMP's default)");
}

bool ReachabilityMap::inGrid(double r, double z) const {
  return r < nr_ * params_.cell && z >= z0_ && z < z0_ + nz_ * params_.cell;
}

int ReachabilityMap::directions() const {
  return kFaces * params_.direction_divisions * params_.direction_divisions;
}

std::size_t ReachabilityMap::bins() const {
  return static_cast<std::size_t>(nr_) * nz_ * directions();
}

std::size_t ReachabilityMap::markedBins() const {
  std::size_t n = 0;
  for (std::uint64_t w : bits_) n += static_cast<std::size_t>(__builtin_popcountll(w));
  return n;
}

void ReachabilityMap::finishDirections() {
  const int n = params_.direction_divisions, nd = directions();
  // 1 bin width between centres takes the 4 bins sharing an edge with one (across cube edges
  // too), 1.75 the 8 around it.
  const double limit = std::cos(std::min(M_PI, params_.direction_neighbourhood * (M_PI / 2) / n));
  std::vector<Eigen::Vector3d> centres;
  for (int d = 0; d < nd; ++d) centres.push_back(directionCentre(d, n));
  direction_neighbours_.assign(nd, {});
  for (int d = 0; d < nd; ++d) {
    for (int e = 0; e < nd; ++e) {
      if (centres[d].dot(centres[e]) >= limit || d == e) direction_neighbours_[d].push_back(e);
    }
  }
}

std::uint64_t ReachabilityMap::key(const Gen3Params& kin, const ReachabilityMapParams& params) {
  Fnv f;
  f.value(kFormatVersion);
  for (int i = 0; i < kGen3Joints; ++i) f.value(kin.lower[i]);
  for (int i = 0; i < kGen3Joints; ++i) f.value(kin.upper[i]);
  for (int i = 0; i < 16; ++i) f.value(kin.flange_from_tcp.matrix().data()[i]);
  f.value(params.cell);
  f.value(params.direction_divisions);
  f.value(params.direction_neighbourhood);
  f.value(static_cast<std::uint64_t>(params.samples));
  f.value(params.seed);
  return f.h;
}

ReachabilityMap ReachabilityMap::build(const Gen3Kinematics& kin,
                                       const ReachabilityMapParams& params) {
  params.validate();
  const Gen3Params& kp = kin.params();
  if (!continuous(kp.lower[0], kp.upper[0])) {
    throw Error(
        "ReachabilityMap: J1 has finite limits, so the map's symmetry about the base z axis "
        "does not hold; use exact IK alone (reachabilityPredicate without a map)");
  }
  ReachabilityMap m;
  m.params_ = params;
  m.key_ = key(kp, params);
  m.j1_sign_ = j1Sign(kin);
  const double reach = kin.reachBound(), cell = params.cell;
  m.z0_ = -reach;
  m.nr_ = static_cast<int>(std::ceil(reach / cell)) + 1;
  m.nz_ = static_cast<int>(std::ceil(2 * reach / cell)) + 1;
  const int n = params.direction_divisions, nd = m.directions();
  const std::size_t cells = static_cast<std::size_t>(m.nr_) * m.nz_;
  const std::size_t slots = cells * kFaces;

  // One partial map per thread, merged below; a slot keeps the sample of lowest (score, index),
  // so the result does not depend on which thread drew which chunk.
  struct Partial {
    std::vector<std::uint64_t> bits;
    std::vector<double> score;
    std::vector<std::uint64_t> index;
    std::vector<JointVector> q;
  };
  auto fresh = [&] {
    Partial p;
    p.bits.assign((cells * nd + 63) / 64, 0);
    p.score.assign(slots, std::numeric_limits<double>::infinity());
    p.index.assign(slots, 0);
    p.q.assign(slots, JointVector::Zero());
    return p;
  };
  Partial all = fresh();
  const std::size_t chunks = (params.samples + kChunk - 1) / kChunk;
  std::mutex merge;
  const int threads = params.threads;
#pragma omp parallel num_threads(threads > 0 ? threads : omp_get_max_threads())
  {
    Partial local = fresh();
    std::vector<JointVector> qs;
#pragma omp for schedule(dynamic, 1)
    for (std::ptrdiff_t c = 0; c < static_cast<std::ptrdiff_t>(chunks); ++c) {
      const auto uc = static_cast<std::uint64_t>(c);
      std::seed_seq seq{static_cast<std::uint32_t>(params.seed),
                        static_cast<std::uint32_t>(params.seed >> 32),
                        static_cast<std::uint32_t>(uc), static_cast<std::uint32_t>(uc >> 32)};
      std::mt19937_64 rng(seq);
      const std::size_t begin = static_cast<std::size_t>(c) * kChunk;
      const std::size_t count = std::min(kChunk, params.samples - begin);
      qs.assign(count, JointVector::Zero());
      for (JointVector& q : qs) {
        for (int i = 1; i < kGen3Joints; ++i) {
          const bool cont = continuous(kp.lower[i], kp.upper[i]);
          q[i] = std::uniform_real_distribution<double>(cont ? -M_PI : kp.lower[i],
                                                        cont ? M_PI : kp.upper[i])(rng);
        }
      }
      const std::vector<Pose> poses = kin.baseFromTcp(qs);
      for (std::size_t s = 0; s < count; ++s) {
        const Local l = toLocal(poses[s]);
        const int ir = static_cast<int>(std::floor(l.r / cell));
        const int iz = static_cast<int>(std::floor((l.z - m.z0_) / cell));
        if (ir < 0 || ir >= m.nr_ || iz < 0 || iz >= m.nz_) continue;
        const std::size_t ci = static_cast<std::size_t>(ir) * m.nz_ + iz;
        const int d = directionBin(l.approach, n);
        const std::size_t bit = ci * nd + d;
        local.bits[bit / 64] |= std::uint64_t{1} << (bit % 64);
        const int face = d / (n * n);
        const std::size_t slot = ci * kFaces + face;
        Eigen::Vector3d axis = Eigen::Vector3d::Zero();
        axis[face / 2] = face % 2 ? -1.0 : 1.0;
        const double dr = l.r / cell - (ir + 0.5), dz = (l.z - m.z0_) / cell - (iz + 0.5);
        const double score = dr * dr + dz * dz + (1.0 - l.approach.dot(axis));
        const std::uint64_t index = begin + s;
        if (score < local.score[slot] ||
            (score == local.score[slot] && index < local.index[slot])) {
          local.score[slot] = score;
          local.index[slot] = index;
          local.q[slot] = qs[s];
          local.q[slot][0] = -m.j1_sign_ * l.azimuth;  // the J1 offset to azimuth 0
        }
      }
    }
    std::lock_guard<std::mutex> lock(merge);
    for (std::size_t w = 0; w < all.bits.size(); ++w) all.bits[w] |= local.bits[w];
    for (std::size_t k = 0; k < slots; ++k) {
      if (local.score[k] < all.score[k] ||
          (local.score[k] == all.score[k] && local.index[k] < all.index[k])) {
        all.score[k] = local.score[k];
        all.index[k] = local.index[k];
        all.q[k] = local.q[k];
      }
    }
  }
  m.bits_ = std::move(all.bits);
  m.seeds_.assign(slots * kGen3Joints, std::numeric_limits<float>::quiet_NaN());
  for (std::size_t k = 0; k < slots; ++k) {
    if (!std::isfinite(all.score[k])) continue;
    for (int i = 0; i < kGen3Joints; ++i)
      m.seeds_[k * kGen3Joints + i] = static_cast<float>(all.q[k][i]);
  }
  m.finishDirections();
  return m;
}

void ReachabilityMap::save(const std::string& path) const {
  std::string out(kMagic, sizeof kMagic);
  put(out, kFormatVersion);
  put(out, key_);
  put(out, params_.cell);
  put(out, static_cast<std::int32_t>(params_.direction_divisions));
  put(out, params_.direction_neighbourhood);
  put(out, static_cast<std::uint64_t>(params_.samples));
  put(out, params_.seed);
  put(out, z0_);
  put(out, static_cast<std::int32_t>(nr_));
  put(out, static_cast<std::int32_t>(nz_));
  put(out, static_cast<std::int32_t>(j1_sign_));
  put(out, static_cast<std::uint64_t>(bits_.size()));
  out.append(reinterpret_cast<const char*>(bits_.data()), bits_.size() * sizeof(std::uint64_t));
  put(out, static_cast<std::uint64_t>(seeds_.size()));
  out.append(reinterpret_cast<const char*>(seeds_.data()), seeds_.size() * sizeof(float));
  Fnv f;
  f.add(out.data(), out.size());
  put(out, f.h);
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file.write(out.data(), static_cast<std::streamsize>(out.size()));
  file.close();
  if (!file) {
    throw Error("ReachabilityMap::save: cannot write " + path +
                "; give a writable cache folder (or none)");
  }
}

std::optional<ReachabilityMap> ReachabilityMap::load(const std::string& path,
                                                     std::uint64_t expected_key, std::string* why) {
  auto fail = [why](const std::string& reason) -> std::optional<ReachabilityMap> {
    if (why) *why = reason;
    return std::nullopt;
  };
  // Only a regular file is opened (a FIFO would block, /dev/zero never end), its header first:
  // the file must have the size the header gives before anything more is read.
  const RegularFileRead head =
      readRegularFile(path, std::numeric_limits<std::uint64_t>::max(), kHeaderBytes);
  if (!head.bytes) return fail(head.problem);
  if (head.bytes->size() < kHeaderBytes) return fail("is truncated");
  if (std::memcmp(head.bytes->data(), kMagic, sizeof kMagic) != 0) {
    return fail("is not a reachability map");
  }
  const std::uint64_t expected = sizeFromHeader(*head.bytes);
  if (expected == 0) return fail("has an invalid grid");
  if (head.size != expected) {
    return fail("holds " + std::to_string(head.size) + " bytes where its header says " +
                std::to_string(expected) + " (truncated, or not a file Palpate wrote)");
  }
  const RegularFileRead whole = readRegularFile(path, expected);
  if (!whole.bytes) return fail(whole.problem);
  const std::string& buf = *whole.bytes;
  Fnv f;
  f.add(buf.data(), buf.size() - sizeof(std::uint64_t));
  std::uint64_t stored_sum = 0;
  std::memcpy(&stored_sum, buf.data() + buf.size() - sizeof stored_sum, sizeof stored_sum);
  if (std::memcmp(buf.data(), kMagic, sizeof kMagic) != 0) return fail("is not a reachability map");
  if (stored_sum != f.h) return fail("is corrupt (checksum mismatch)");
  Reader r{buf, sizeof kMagic};
  std::uint32_t version = 0;
  std::int32_t divisions = 0, nr = 0, nz = 0, sign = 0;
  std::uint64_t samples = 0, words = 0, floats = 0;
  ReachabilityMap m;
  if (!r.get(&version) || version != kFormatVersion) return fail("has another format version");
  if (!r.get(&m.key_) || m.key_ != expected_key) return fail("was made for another configuration");
  if (!r.get(&m.params_.cell) || !r.get(&divisions) || !r.get(&m.params_.direction_neighbourhood) ||
      !r.get(&samples) || !r.get(&m.params_.seed) || !r.get(&m.z0_) || !r.get(&nr) || !r.get(&nz) ||
      !r.get(&sign)) {
    return fail("is truncated");
  }
  m.params_.direction_divisions = divisions;
  m.params_.samples = static_cast<std::size_t>(samples);
  m.nr_ = nr;
  m.nz_ = nz;
  m.j1_sign_ = sign;
  try {
    m.params_.validate();
  } catch (const Error&) {
    return fail("has invalid parameters");
  }
  if (nr <= 0 || nz <= 0 || nr > 100000 || nz > 100000 || (sign != 1 && sign != -1)) {
    return fail("has an invalid grid");
  }
  const std::size_t cells = static_cast<std::size_t>(nr) * nz;
  if (!r.get(&words) || words != (cells * m.directions() + 63) / 64) return fail("is inconsistent");
  if (buf.size() - r.at < words * sizeof(std::uint64_t)) return fail("is truncated");
  m.bits_.resize(words);
  if (!r.bytes(m.bits_.data(), words * sizeof(std::uint64_t))) return fail("is truncated");
  if (!r.get(&floats) || floats != cells * kFaces * kGen3Joints) return fail("is inconsistent");
  if (buf.size() - r.at < floats * sizeof(float)) return fail("is truncated");
  m.seeds_.resize(floats);
  if (!r.bytes(m.seeds_.data(), floats * sizeof(float))) return fail("is truncated");
  if (r.at + sizeof(std::uint64_t) != buf.size()) return fail("has trailing bytes");
  m.finishDirections();
  return m;
}

bool ReachabilityMap::mayReach(const Pose& pose) const {
  if (!pose.matrix().allFinite()) throw Error("ReachabilityMap::mayReach: the pose is not finite");
  const Local l = toLocal(pose);
  if (!inGrid(l.r, l.z)) return false;  // farther than the arm reaches
  const double cell = params_.cell;
  const int ir = static_cast<int>(std::floor(l.r / cell));
  const int iz = static_cast<int>(std::floor((l.z - z0_) / cell));
  if (ir <= 1) return true;  // the azimuth is ill-defined near the axis: no verdict there
  const int nd = directions();
  const std::vector<int>& dirs =
      direction_neighbours_[directionBin(l.approach, params_.direction_divisions)];
  for (int a = ir - 1; a <= ir + 1; ++a) {
    for (int b = iz - 1; b <= iz + 1; ++b) {
      if (a < 0 || a >= nr_ || b < 0 || b >= nz_) continue;
      const std::size_t base = (static_cast<std::size_t>(a) * nz_ + b) * nd;
      for (int d : dirs) {
        const std::size_t bit = base + d;
        if (bits_[bit / 64] >> (bit % 64) & 1u) return true;
      }
    }
  }
  return false;
}

std::optional<JointVector> ReachabilityMap::warmStart(const Pose& pose) const {
  if (!pose.matrix().allFinite()) throw Error("ReachabilityMap::warmStart: the pose is not finite");
  const Local l = toLocal(pose);
  if (!inGrid(l.r, l.z)) return std::nullopt;
  const int n = params_.direction_divisions;
  const int ir = static_cast<int>(std::floor(l.r / params_.cell));
  const int iz = static_cast<int>(std::floor((l.z - z0_) / params_.cell));
  const int face = directionBin(l.approach, n) / (n * n);
  // The pose's own cell first, then its 8 neighbours.
  constexpr int kOrder[9][2] = {{0, 0},   {-1, 0}, {1, 0},  {0, -1}, {0, 1},
                                {-1, -1}, {-1, 1}, {1, -1}, {1, 1}};
  for (const auto& o : kOrder) {
    const int a = ir + o[0], b = iz + o[1];
    if (a < 0 || a >= nr_ || b < 0 || b >= nz_) continue;
    const float* s =
        &seeds_[((static_cast<std::size_t>(a) * nz_ + b) * kFaces + face) * kGen3Joints];
    if (std::isnan(s[0])) continue;
    JointVector q;
    for (int i = 0; i < kGen3Joints; ++i) q[i] = s[i];
    q[0] = std::remainder(q[0] + j1_sign_ * l.azimuth, 2 * M_PI);
    return q;
  }
  return std::nullopt;
}

ReachabilityMapLoad loadOrBuildReachabilityMap(const Gen3Kinematics& kin,
                                               const ReachabilityMapParams& params,
                                               const std::string& cache_dir) {
  namespace fs = std::filesystem;
  params.validate();
  const auto t0 = std::chrono::steady_clock::now();
  ReachabilityMapLoad out;
  const std::uint64_t key = ReachabilityMap::key(kin.params(), params);
  if (!cache_dir.empty()) {
    std::ostringstream name;
    name << "gen3_reach_" << std::hex << key << ".bin";
    out.path = (fs::path(cache_dir) / name.str()).string();
    std::error_code ec;
    if (fs::exists(out.path, ec)) {
      std::string why;
      if (auto m = ReachabilityMap::load(out.path, key, &why)) {
        out.map = std::make_shared<const ReachabilityMap>(std::move(*m));
        out.ms = msSince(t0);
        return out;
      }
      out.note = "the reachability map cache " + out.path + " " + why + ": rebuilt it";
    }
  }
  out.map = std::make_shared<const ReachabilityMap>(ReachabilityMap::build(kin, params));
  out.built = true;
  if (!out.path.empty()) {
    const std::string tmp = out.path + "." + std::to_string(::getpid()) + ".tmp";
    try {
      fs::create_directories(cache_dir);
      out.map->save(tmp);
      fs::rename(tmp, out.path);
    } catch (const std::exception& e) {
      std::error_code ec;
      fs::remove(tmp, ec);
      out.note += std::string(out.note.empty() ? "" : "; ") + "the reachability map could not be " +
                  "cached in " + cache_dir + " (" + e.what() + "): it lives in this process only";
    }
  }
  out.ms = msSince(t0);
  return out;
}

std::shared_ptr<const ReachabilityMap> sharedReachabilityMap(const Gen3Kinematics& kin,
                                                             const ReachabilityMapParams& params,
                                                             const std::string& cache_dir) {
  if (!continuous(kin.params().lower[0], kin.params().upper[0])) return nullptr;
  static std::mutex mutex;
  static std::map<std::uint64_t, std::shared_ptr<const ReachabilityMap>> maps;
  const std::uint64_t key = ReachabilityMap::key(kin.params(), params);
  std::lock_guard<std::mutex> lock(mutex);  // one build per key, the others wait for it
  auto it = maps.find(key);
  if (it != maps.end()) return it->second;
  ReachabilityMapLoad loaded = loadOrBuildReachabilityMap(kin, params, cache_dir);
  if (!loaded.note.empty()) std::cerr << "palpate: " << loaded.note << "\n";
  maps.emplace(key, loaded.map);
  return loaded.map;
}

std::string defaultReachabilityCacheDir() {
  if (const char* p = std::getenv("PALPATE_CACHE_DIR"); p && *p) return p;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) {
    return (std::filesystem::path(x) / "palpate").string();
  }
  if (const char* h = std::getenv("HOME"); h && *h) {
    return (std::filesystem::path(h) / ".cache" / "palpate").string();
  }
  return {};
}

GraspReach reachWithMap(const Gen3Kinematics& kin, const ReachabilityMap& map, const Grasp& grasp,
                        const ReachParams& params) {
  const double d = params.pre_grasp_distance;
  if (!(d >= 0) || !std::isfinite(d) || !grasp.frame.matrix().allFinite()) {
    return kin.reach(grasp, params);  // which throws the usual error
  }
  const Pose base_from_grasp = kin.baseFromWorld() * grasp.frame;
  const Pose base_from_pre = preGraspPose(base_from_grasp, d);
  if (!map.mayReach(base_from_grasp) || !map.mayReach(base_from_pre)) return {};
  ReachWarmStart warm;
  warm.pre_grasp = map.warmStart(base_from_pre);
  warm.grasp = map.warmStart(base_from_grasp);
  return kin.reach(grasp, params, warm);
}

std::function<bool(const Grasp&)> reachabilityPredicate(
    std::shared_ptr<const Gen3Kinematics> kinematics, std::shared_ptr<const ReachabilityMap> map,
    const ReachParams& params) {
  if (!map) return reachabilityPredicate(std::move(kinematics), params);
  if (!kinematics) throw Error("reachabilityPredicate: no kinematics given");
  if (map->key() != ReachabilityMap::key(kinematics->params(), map->params())) {
    throw Error(
        "reachabilityPredicate: the reachability map was built for other joint limits or "
        "another tool; build it for these kinematics (loadOrBuildReachabilityMap)");
  }
  return [kinematics, map, params](const Grasp& g) {
    return reachWithMap(*kinematics, *map, g, params).reachable;
  };
}

}  // namespace palpate::hw
