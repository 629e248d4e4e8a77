# fastddsgen 2.3 calls register<idl>Types() from EVERY constructor of a generated type, and that
# function re-adds every type object to the TypeObjectFactory each time: constructing a message then
# costs ~100 us. Make the registration run once per process (std::call_once).
file(READ ${FILE} text)
string(FIND "${text}" "register_types_once_patched" already)
if(already EQUAL -1)
  string(REPLACE "void register${IDL}Types()\n{" "static void register${IDL}Types_all()\n{" text "${text}")
  string(APPEND text "\n#include <mutex>\n// register_types_once_patched\nvoid register${IDL}Types()\n{\n    static std::once_flag once;\n    std::call_once(once, register${IDL}Types_all);\n}\n")
  file(WRITE ${FILE} "${text}")
endif()
