#pragma once

#include <string>

namespace palpate::app {

// The folder with Palpate's resources (hands/, samples/, studies/), found at run time: the
// PALPATE_RESOURCES environment variable when set; else <prefix>/share/palpate beside an installed
// executable (<prefix>/bin/palpate); else the source tree's resources/ (a build-tree executable).
// Throws palpate::Error naming the places looked at when none has them.
std::string resourceDir();
std::string samplesDir();        // resourceDir()/samples
std::string defaultStudyPath();  // resourceDir()/studies/sample_study.yaml
std::string paperStudyPath();    // resourceDir()/studies/paper_study.yaml

}  // namespace palpate::app
