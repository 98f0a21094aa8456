// The scripted annotators' rule names (saliency_scores.h; docs/method.md "Annotation task"), apart
// from the rules themselves so that the study file's reader (and its fuzz target) needs no normals.

#include <string>
#include <vector>

#include "palpate/core/error.h"
#include "palpate/core/saliency_scores.h"

namespace palpate {

const char* toString(AnnotationRule rule) {
  switch (rule) {
    case AnnotationRule::kCurvatureDecile:
      return "curvature_decile";
    case AnnotationRule::kNormalEdges:
      return "normal_edges";
  }
  return "?";
}

const std::vector<AnnotationRule>& allAnnotationRules() {
  static const std::vector<AnnotationRule> rules{AnnotationRule::kCurvatureDecile,
                                                 AnnotationRule::kNormalEdges};
  return rules;
}

AnnotationRule annotationRuleFromString(const std::string& text) {
  std::string names;
  for (AnnotationRule r : allAnnotationRules()) {
    if (text == toString(r)) return r;
    names += std::string(names.empty() ? "" : ", ") + toString(r);
  }
  throw Error("unknown annotation rule '" + text + "'; use one of " + names);
}

}  // namespace palpate
