// Fuzz target: YAML anchors and aliases in a study file (study study_definition.h
// parseStudyDefinition). The input drives a generator rather than being the text itself, so that
// almost every run reaches the alias expansion: a valid study whose `backend_params` and `method`
// hold a tree where each node is a scalar, a new anchored list or mapping, or an alias of an
// anchor defined before it (aliases of aliases nest, as in an alias bomb). A palpate::Error is a
// correct answer; a definition that loads must stay near the size of its text (the reader bounds
// the expanded tree by the text's length, docs/robustness.md), and every run must end quickly
// and in bounded memory (scripts/fuzz: -timeout, -rss_limit_mb).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "palpate/core/error.h"
#include "palpate/study/study_definition.h"

namespace {

class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t next() { return pos_ < size_ ? data_[pos_++] : 0; }
  bool done() const { return pos_ >= size_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_, pos_ = 0;
};

// Appends a flow-style YAML node to `out`.
void node(Bytes& in, std::vector<std::string>& anchors, int depth, std::string& out) {
  const std::uint8_t op = in.next();
  const int kind = depth > 12 || in.done() ? op % 2 : op % 5;
  if (kind == 0) {  // scalar
    static const char* const kScalars[] = {"1", "x", "-500", "true", "1e30", "~", "\"q\"", "2.5"};
    out += kScalars[(op >> 3) % 8];
    return;
  }
  if (kind == 1) {  // alias of an earlier anchor (or a scalar when there is none yet)
    if (anchors.empty()) {
      out += "0";
    } else {
      out += "*" + anchors[(op >> 3) % anchors.size()];
    }
    return;
  }
  const bool anchored = (op >> 3) & 1;
  std::string anchor;
  if (anchored) {
    anchor = "a" + std::to_string(anchors.size());
    out += "&" + anchor + " ";
  }
  const int children = 1 + (in.next() % 12);
  const bool map = kind == 3;
  out += map ? "{" : "[";
  for (int i = 0; i < children; ++i) {
    if (i) out += ", ";
    // Keys repeat on purpose now and then (a key given twice must be refused).
    if (map) out += "k" + std::to_string(in.next() % (children + 1)) + ": ";
    node(in, anchors, depth + 1, out);
  }
  out += map ? "}" : "]";
  if (anchored) anchors.push_back(anchor);  // defined once complete, as YAML requires
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool made_mesh = [] {
    const std::uint8_t obj[] = "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nf 1 2 3\n";
    palpate::fuzz::writeScratch("box.obj", obj, sizeof(obj) - 1);
    return true;
  }();
  (void)made_mesh;
  Bytes in(data, size);
  std::vector<std::string> anchors;
  std::string params, method;
  node(in, anchors, 0, params);
  // method: a mapping of known sections (pool, saliency) whose values come from the generator,
  // with aliases reaching back into backend_params.
  method = "{pool: ";
  node(in, anchors, 1, method);
  method += ", saliency: ";
  node(in, anchors, 1, method);
  method += "}";
  const std::string text = "palpate_study: 1\ntitle: aliases\nbackend_params: {tree: " + params +
                           "}\nmethod: " + method +
                           "\nobjects:\n  - {name: box, mesh: box.obj}\nparticipants: [P01]\n";
  const std::string path = (palpate::fuzz::scratchDir() / "study.yaml").string();
  try {
    const palpate::study::StudyDefinition def = palpate::study::parseStudyDefinition(text, path);
    // Loaded: the expanded tree must be bounded by the text (16 nodes per byte and slack).
    const std::size_t dumped = def.backend_params.dump().size() + def.method.dump().size();
    if (dumped > 64 * (4096 + 16 * text.size())) __builtin_trap();
  } catch (const palpate::Error&) {
  }
  return 0;
}
