#pragma once

// Helpers shared by the fuzz targets: the readers under test take paths, so each input is written
// to a per-process scratch file first.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "../common/temp_dir.h"

namespace palpate::fuzz {

// A scratch folder of this process (libFuzzer's -jobs/-workers run several at once): the tests'
// one temporary-folder helper, a unique name per process.
inline const std::filesystem::path& scratchDir() {
  static const palpate::testing::TempDir dir("palpate-fuzz");
  static const std::filesystem::path path = dir.fsPath();
  return path;
}

inline std::string writeScratch(const std::string& name, const std::uint8_t* data,
                                std::size_t size) {
  const std::string path = (scratchDir() / name).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace palpate::fuzz
