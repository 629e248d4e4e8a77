#include "satsim/link/telecommand_frame.h"

#include <zlib.h>

#include "satsim/link/telecommand_dictionary.h"

namespace satsim::link {

namespace {
void Put(std::vector<unsigned char>& b, const void* p, size_t n) {
  // Little-endian on this platform (x86-64, aarch64): the bytes as stored.
  const auto* c = static_cast<const unsigned char*>(p);
  b.insert(b.end(), c, c + n);
}
}  // namespace

uint32_t TelecommandCrc32(const TcFrame& f) {
  std::vector<unsigned char> b;
  Put(b, &f.sequence_number, 4);
  Put(b, &f.command, 4);
  Put(b, &f.exec_time_ns, 8);
  for (double a : f.args) Put(b, &a, 8);
  return static_cast<uint32_t>(crc32(crc32(0L, Z_NULL, 0), b.data(), static_cast<uInt>(b.size())));
}

const char* TcName(int32_t c) {
  const TcDefinition* d = FindTelecommand(c);
  return d ? d->name : "UNKNOWN";
}

}  // namespace satsim::link
