// Helpers for the libFuzzer targets (docs/reliability.md, scripts/fuzz.sh).
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

namespace satsim::fuzz {

// The input as a file (the loaders under test read paths): one file per fuzzing process, rewritten.
inline std::string AsFile(const uint8_t* data, size_t size, const char* suffix) {
  static const std::string path = "/tmp/satsim-fuzz-" + std::to_string(getpid()) + suffix;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) __builtin_trap();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) __builtin_trap();
  std::fclose(f);
  return path;
}

}  // namespace satsim::fuzz
