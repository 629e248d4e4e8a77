// libFuzzer target: the CDR decoder on the project's own IDL (every topic type), as satsim-export reads
// a recording's payloads. The first byte picks the type, the rest is the payload.
#include <cctype>
#include <string>
#include <vector>

#include "idl_schema.h"
#include "satsim_idl_text.h"

using satsim::recorder::IdlError;
using satsim::recorder::IdlSchema;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const IdlSchema schema = IdlSchema::Parse(kSatsimIdl);
  static const std::vector<std::string> types = [] {
    std::vector<std::string> v;
    const std::string idl = kSatsimIdl;
    for (size_t at = idl.find("struct "); at != std::string::npos; at = idl.find("struct ", at + 7)) {
      size_t end = at + 7;
      while (end < idl.size() && (std::isalnum(static_cast<unsigned char>(idl[end])) || idl[end] == '_')) ++end;
      v.push_back(idl.substr(at + 7, end - at - 7));
    }
    return v;
  }();
  if (size < 1 || types.empty()) return 0;
  try {
    schema.Decode(types[data[0] % types.size()], data + 1, size - 1);
  } catch (const IdlError&) {
  }
  return 0;
}
