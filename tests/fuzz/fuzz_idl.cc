// libFuzzer target: the IDL parser and the CDR decoder behind satsim-export. The input is IDL text, a
// NUL byte, then a payload decoded as every struct the IDL defines.
#include <cctype>
#include <cstring>
#include <string>

#include "idl_schema.h"

using satsim::recorder::IdlError;
using satsim::recorder::IdlSchema;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const uint8_t* nul = static_cast<const uint8_t*>(std::memchr(data, 0, size));
  const size_t idl_size = nul ? static_cast<size_t>(nul - data) : size;
  const std::string idl(reinterpret_cast<const char*>(data), idl_size);
  try {
    const IdlSchema s = IdlSchema::Parse(idl);
    if (!nul) return 0;
    const uint8_t* payload = nul + 1;
    const size_t payload_size = size - idl_size - 1;
    // Every struct name that appears in the text after "struct ".
    for (size_t at = idl.find("struct "); at != std::string::npos; at = idl.find("struct ", at + 7)) {
      size_t end = at + 7;
      while (end < idl.size() && (std::isalnum(static_cast<unsigned char>(idl[end])) || idl[end] == '_')) ++end;
      const std::string name = idl.substr(at + 7, end - at - 7);
      if (!s.FindStruct(name)) continue;
      try {
        s.Decode(name, payload, payload_size);
      } catch (const IdlError&) {
      }
    }
  } catch (const IdlError&) {
  }
  return 0;
}
