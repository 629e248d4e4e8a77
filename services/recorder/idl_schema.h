// The structure of the recorded types, read from IDL text (the recording stores idl/satsim.idl in its
// meta table), and a decoder of their CDR payloads into flat columns: what satsim-export writes.
//
// Why not Fast DDS's DynamicTypes: 2.9 crashes building dynamic types of structs with sequences
// (see services/runtime/src/dds_bus.cc), and a recording must stay readable without the code that
// wrote it. The IDL subset is the one idl/satsim.idl uses (and DDS-NOTES recommends): modules, enums,
// structs, the primitive types, bounded strings, bounded sequences, fixed 1-D arrays, @key.
//
// CDR as Fast CDR 1.x writes it (XCDR1, "DDS_CDR"): a 4-byte encapsulation header (byte 1: 0 big-,
// 1 little-endian), then every primitive aligned to its size (at most 8) counted from the end of the
// header; enums as uint32; strings as uint32 length (with the NUL) and the bytes; sequences as uint32
// count and the elements; arrays as their elements.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace satsim::recorder {

class IdlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct IdlType {
  enum Kind { kPrimitive, kString, kSequence, kNamed };
  Kind kind = kPrimitive;
  std::string name;                 // primitive ("double", "unsigned long long", ...) or struct/enum name
  int bound = 0;                    // string / sequence bound (0 = unbounded)
  std::shared_ptr<IdlType> element;   // sequence element type
};

struct IdlMember {
  std::string name;
  IdlType type;
  int array_length = 0;   // fixed 1-D array length (0 = not an array)
  bool key = false;
  std::string unit;       // from the member's comment "[unit]", else from the name's suffix, else ""
};

// Bounds for untrusted IDL text and payloads (a recording's stored IDL is read as untrusted input).
constexpr size_t kMaxIdlBytes = 4u << 20;              // IDL text
constexpr int kMaxIdlDepth = 16;                        // nested modules, sequences of sequences
constexpr uint64_t kMaxIdlDecodedValues = 1000000;      // values (and structs) decoded from one sample

struct IdlStruct {
  std::string name;
  std::string scope;   // the enclosing modules, "satsim::msg" ("" at file level)
  std::vector<IdlMember> members;
};

// One flattened value: column name ("header.step", "p_NB_N[2]", "clock_written[1].count"), unit, and the
// value as text (numbers exactly: %.17g for doubles; enums by their name).
struct FlatValue {
  std::string column, unit, text;
};

class IdlSchema {
 public:
  // Parses IDL text; IdlError names the line and what was expected.
  static IdlSchema Parse(const std::string& idl_text);

  // A struct by its plain or scoped name ("PlantTruth" or "satsim::msg::PlantTruth"); nullptr if unknown.
  const IdlStruct* FindStruct(const std::string& name) const;
  bool IsEnum(const std::string& name) const { return enums_.count(Plain(name)) > 0; }
  // An enum's names in the order of their values; nullptr if it is not one.
  const std::vector<std::string>* EnumValues(const std::string& name) const {
    auto it = enums_.find(Plain(name));
    return it == enums_.end() ? nullptr : &it->second;
  }

  // Decodes one payload (with its encapsulation header) of struct `type_name` into flat values, in
  // declaration order. IdlError on a truncated or malformed payload (names the field and the offset).
  std::vector<FlatValue> Decode(const std::string& type_name, const uint8_t* data, size_t size) const;

  // A self-contained IDL text of one struct: every enum and struct it references (each before its first
  // use, each inside its own modules), then the struct itself, with their @key annotations and bounds. What
  // a reader that knows nothing else (Foxglove's "omgidl" schema encoding) needs to decode its CDR.
  // IdlError if the struct is unknown.
  std::string SelfContainedIdl(const std::string& type_name) const;
  // "satsim::msg::PlantTruth" for "PlantTruth" or the scoped name; IdlError if unknown.
  std::string ScopedName(const std::string& type_name) const;

  // The unit a name implies by its suffix (_deg -> deg, _km -> km, _ns -> ns, ...); "" for none.
  static std::string UnitFromName(const std::string& name);

 private:
  static std::string Plain(const std::string& name);
  std::map<std::string, IdlStruct> structs_;
  std::map<std::string, std::vector<std::string>> enums_;
  std::map<std::string, std::string> enum_scopes_;
};

}  // namespace satsim::recorder
