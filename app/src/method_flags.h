#pragma once

// Command-line flags derived from the method's parameter description (core/method_params.h;
// docs/architecture.md "The parameter description"): each flag gets its help, its default and a
// type and range check from the description, so that a value out of range, a negative count or a
// number too large for its type is refused before anything runs (exit code 2).

#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

#include "palpate/core/method_params.h"
#include "palpate/core/scene.h"

namespace palpate::app {

// Adds the described parameter whose flag is `flag` (e.g. "--samples"), bound to its field in
// `params` (which must outlive the command). Throws InternalError for a flag not described.
CLI::Option* addMethodFlag(CLI::App* cmd, MethodParams& params, const std::string& flag);

// Largest --object index accepted (a scene holds far fewer objects; the bound keeps the value in an
// int).
constexpr long long kMaxObjectIndex = 100000;
// Most points sampled from a mesh file (a 10^7-point cloud is about 0.5 GB in memory).
constexpr long long kMaxMeshSamples = 10000000;

// A type and range check for an option that is not a method parameter: a whole number (no sign
// when lo >= 0, no wrap) in [lo, hi].
CLI::Validator wholeNumberIn(long long lo, long long hi, const std::string& what);
// A number (finite) in [lo, hi].
CLI::Validator numberIn(double lo, double hi, const std::string& what);
// A seed: a whole number in [0, 2^64 - 1], no sign.
CLI::Validator seedNumber(const std::string& what);

// Adds --segmentation (convexity | euclidean; default ScenePrep's), bound to `mode`, which must
// outlive the command.
CLI::Option* addSegmentationFlag(CLI::App* cmd, ScenePrep::Segmentation& mode);
// The flag's name of a segmentation mode: "convexity" or "euclidean".
const char* segmentationName(ScenePrep::Segmentation mode);

}  // namespace palpate::app
