# Writes the IDL's text into a header (kSatsimIdl): recordings carry the type descriptions.
file(READ ${IDL} text)
file(WRITE ${OUT} "// Generated from idl/satsim.idl: do not edit.\n#pragma once\ninline constexpr const char* kSatsimIdl = R\"SATSIMIDL(${text})SATSIMIDL\";\n")
