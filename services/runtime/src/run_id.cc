#include "satsim/runtime/run_id.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace satsim::runtime {

void CheckRunId(const std::string& run_id, const std::string& what) {
  const bool ok = !run_id.empty() && run_id.size() <= 64 &&
                  std::all_of(run_id.begin(), run_id.end(), [](char ch) {
                    return (ch >= '0' && ch <= '9') || (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                           ch == '-' || ch == '_';
                  });
  if (!ok) {
    throw std::invalid_argument(what + " = '" + run_id + "': a run id is 1 to 64 characters of 0-9, a-z, A-Z, '-' and '_'");
  }
}

std::string NewRunId() {
  uint8_t b[8] = {};
  const int fd = open("/dev/urandom", O_RDONLY | O_CLOEXEC);
  if (fd < 0 || read(fd, b, sizeof b) != static_cast<ssize_t>(sizeof b)) {
    if (fd >= 0) close(fd);
    throw std::runtime_error("cannot read /dev/urandom for a run id");
  }
  close(fd);
  char buf[17];
  std::snprintf(buf, sizeof buf, "%02x%02x%02x%02x%02x%02x%02x%02x", b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]);
  return buf;
}

std::string RunPartition(const std::string& run_id) { return "satsim.run." + run_id; }

}  // namespace satsim::runtime
