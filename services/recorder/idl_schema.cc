#include "idl_schema.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <functional>
#include <set>

namespace satsim::recorder {

namespace {

// ------------------------------------------------------------------------------------ tokenizer
struct Token {
  std::string text;
  int line = 0;
};

struct Lexed {
  std::vector<Token> tokens;
  std::map<int, std::string> comment_of_line;   // the // comment that ends a line
};

Lexed Lex(const std::string& s) {
  Lexed out;
  int line = 1;
  size_t i = 0;
  while (i < s.size()) {
    const char c = s[i];
    if (c == '\n') {
      ++line;
      ++i;
    } else if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
    } else if (c == '/' && i + 1 < s.size() && s[i + 1] == '/') {
      const size_t end = s.find('\n', i);
      out.comment_of_line[line] += s.substr(i + 2, end == std::string::npos ? std::string::npos : end - i - 2);
      i = end == std::string::npos ? s.size() : end;
    } else if (c == '/' && i + 1 < s.size() && s[i + 1] == '*') {
      const size_t end = s.find("*/", i + 2);
      if (end == std::string::npos) throw IdlError("IDL line " + std::to_string(line) + ": unterminated /* comment");
      for (size_t k = i; k < end; ++k) line += s[k] == '\n';
      i = end + 2;
    } else if (c == '#') {   // preprocessor lines (#include, #pragma): not used by the types
      const size_t end = s.find('\n', i);
      i = end == std::string::npos ? s.size() : end;
    } else if (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '@') {
      size_t j = i + 1;
      while (j < s.size() && (std::isalnum(static_cast<unsigned char>(s[j])) || s[j] == '_')) ++j;
      out.tokens.push_back({s.substr(i, j - i), line});
      i = j;
    } else if (c == ':' && i + 1 < s.size() && s[i + 1] == ':') {
      out.tokens.push_back({"::", line});
      i += 2;
    } else {
      out.tokens.push_back({std::string(1, c), line});
      ++i;
    }
  }
  return out;
}

const std::set<std::string>& Primitives() {
  static const std::set<std::string> p = {"short",  "unsigned short",     "long",    "unsigned long",
                                          "long long", "unsigned long long", "float", "double",
                                          "boolean", "octet",              "char",    "int8",
                                          "uint8",  "int16",              "uint16",  "int32",
                                          "uint32", "int64",              "uint64"};
  return p;
}

size_t PrimitiveSize(const std::string& p) {
  if (p == "boolean" || p == "octet" || p == "char" || p == "int8" || p == "uint8") return 1;
  if (p == "short" || p == "unsigned short" || p == "int16" || p == "uint16") return 2;
  if (p == "long" || p == "unsigned long" || p == "float" || p == "int32" || p == "uint32") return 4;
  return 8;
}

class Parser {
 public:
  explicit Parser(const Lexed& lx) : lx_(lx) {}

  void File(std::map<std::string, IdlStruct>& structs, std::map<std::string, std::vector<std::string>>& enums,
            std::map<std::string, std::string>& enum_scopes) {
    enum_scopes_ = &enum_scopes;
    while (!AtEnd()) Definition(structs, enums);
  }

 private:
  bool AtEnd() const { return pos_ >= lx_.tokens.size(); }
  const Token& Peek() const {
    static const Token end{"<end of file>", 0};
    return AtEnd() ? end : lx_.tokens[pos_];
  }
  int Line() const { return AtEnd() ? (lx_.tokens.empty() ? 0 : lx_.tokens.back().line) : Peek().line; }
  [[noreturn]] void Fail(const std::string& what) const {
    throw IdlError("IDL line " + std::to_string(Line()) + ": expected " + what + ", found '" + Peek().text + "'");
  }
  std::string Next() {
    if (AtEnd()) Fail("more input");
    return lx_.tokens[pos_++].text;
  }
  void Expect(const std::string& t) {
    if (Peek().text != t) Fail("'" + t + "'");
    ++pos_;
  }
  bool Accept(const std::string& t) {
    if (Peek().text != t) return false;
    ++pos_;
    return true;
  }
  std::string Identifier() {
    const std::string t = Peek().text;
    if (t.empty() || !(std::isalpha(static_cast<unsigned char>(t[0])) || t[0] == '_')) Fail("a name");
    ++pos_;
    return t;
  }
  int Number() {
    const std::string t = Peek().text;
    if (t.empty() || t.size() > 9 || !std::all_of(t.begin(), t.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); })) {
      Fail("a number of at most 9 digits");
    }
    ++pos_;
    return std::atoi(t.c_str());
  }
  // Nesting (modules, sequences of sequences): a crafted IDL cannot exhaust the stack.
  struct Nest {
    explicit Nest(Parser& p) : p_(p) {
      if (++p_.depth_ > kMaxIdlDepth) p_.Fail("at most " + std::to_string(kMaxIdlDepth) + " levels of nesting");
    }
    ~Nest() { --p_.depth_; }
    Parser& p_;
  };

  void Definition(std::map<std::string, IdlStruct>& structs, std::map<std::string, std::vector<std::string>>& enums) {
    const Nest nest(*this);
    while (Peek().text[0] == '@') Annotation();
    const std::string kw = Next();
    if (kw == "module") {
      const std::string name = Identifier();
      const std::string outer = scope_;
      scope_ += (scope_.empty() ? "" : "::") + name;
      Expect("{");
      while (!Accept("}")) Definition(structs, enums);
      Accept(";");
      scope_ = outer;
    } else if (kw == "enum") {
      const std::string name = Identifier();
      Expect("{");
      std::vector<std::string> values;
      do {
        if (Peek().text == "}") break;
        values.push_back(Identifier());
      } while (Accept(","));
      Expect("}");
      Expect(";");
      enums[name] = values;
      (*enum_scopes_)[name] = scope_;
    } else if (kw == "struct") {
      IdlStruct st;
      st.name = Identifier();
      st.scope = scope_;
      if (Accept(";")) return;   // forward declaration
      Expect("{");
      while (!Accept("}")) st.members.push_back(Member());
      Expect(";");
      structs[st.name] = st;
    } else {
      --pos_;
      Fail("module, struct or enum");
    }
  }

  // @key, @key(TRUE), @id(3), ... ; returns whether it was @key (true unless @key(FALSE)).
  bool Annotation() {
    const std::string a = Next();
    bool value = true;
    if (Accept("(")) {
      const std::string v = Next();
      if (v == "FALSE" || v == "false") value = false;
      while (!Accept(")")) Next();
    }
    return a == "@key" && value;
  }

  IdlType Type() {
    const Nest nest(*this);
    IdlType t;
    std::string first = Identifier();
    if (first == "unsigned") {
      std::string second = Identifier();
      if (second == "long" && Peek().text == "long") {
        ++pos_;
        second = "long long";
      }
      t.name = "unsigned " + second;
    } else if (first == "long" && Peek().text == "long") {
      ++pos_;
      t.name = "long long";
    } else if (first == "string") {
      t.kind = IdlType::kString;
      if (Accept("<")) {
        t.bound = Number();
        Expect(">");
      }
      return t;
    } else if (first == "sequence") {
      t.kind = IdlType::kSequence;
      Expect("<");
      t.element = std::make_shared<IdlType>(Type());
      if (Accept(",")) t.bound = Number();
      Expect(">");
      return t;
    } else {
      t.name = first;
      while (Accept("::")) t.name = Identifier();   // scoped names resolve by their last part
    }
    if (Primitives().count(t.name)) {
      t.kind = IdlType::kPrimitive;
    } else {
      t.kind = IdlType::kNamed;
    }
    return t;
  }

  IdlMember Member() {
    IdlMember m;
    while (Peek().text[0] == '@') m.key = Annotation() || m.key;
    m.type = Type();
    const int line = Peek().line;
    m.name = Identifier();
    if (Accept("[")) {
      m.array_length = Number();
      Expect("]");
      if (Peek().text == "[") Fail("';' (multi-dimensional arrays are not supported)");
    }
    Expect(";");
    auto c = lx_.comment_of_line.find(line);
    if (c != lx_.comment_of_line.end()) {
      const auto open = c->second.find('[');
      const auto close = c->second.find(']', open == std::string::npos ? 0 : open);
      if (open != std::string::npos && close != std::string::npos) m.unit = c->second.substr(open + 1, close - open - 1);
    }
    if (m.unit == "-") m.unit.clear();   // "[-]": dimensionless
    if (m.unit.empty()) m.unit = IdlSchema::UnitFromName(m.name);
    return m;
  }

  const Lexed& lx_;
  size_t pos_ = 0;
  int depth_ = 0;
  std::string scope_;   // the enclosing modules ("satsim::msg")
  std::map<std::string, std::string>* enum_scopes_ = nullptr;
};

// ------------------------------------------------------------------------------------ decoding
class CdrReader {
 public:
  CdrReader(const uint8_t* data, size_t size) : data_(data), size_(size) {
    if (size < 4) throw IdlError("payload of " + std::to_string(size) + " bytes: shorter than the CDR header");
    if (data[0] != 0 || data[1] > 1) {
      throw IdlError("payload does not start with a plain CDR encapsulation (bytes " + std::to_string(data[0]) + " " +
                     std::to_string(data[1]) + ")");
    }
    little_ = data[1] == 1;
    pos_ = 4;
  }
  uint64_t Unsigned(size_t n, const std::string& field) {
    Align(n);
    Need(n, field);
    uint64_t v = 0;
    for (size_t i = 0; i < n; ++i) {
      const uint64_t b = data_[pos_ + i];
      v |= little_ ? b << (8 * i) : b << (8 * (n - 1 - i));
    }
    pos_ += n;
    return v;
  }
  std::string Bytes(size_t n, const std::string& field) {
    Need(n, field);
    std::string s(reinterpret_cast<const char*>(data_ + pos_), n);
    pos_ += n;
    return s;
  }
  size_t offset() const { return pos_ - 4; }

 private:
  void Align(size_t n) {
    const size_t rel = pos_ - 4;
    pos_ += (n - rel % n) % n;
  }
  void Need(size_t n, const std::string& field) {
    if (pos_ + n > size_) {
      throw IdlError("payload truncated at byte " + std::to_string(pos_ - 4 < size_ ? pos_ - 4 : size_) + " reading " +
                     field + " (payload of " + std::to_string(size_ - 4) + " bytes)");
    }
  }
  const uint8_t* data_;
  size_t size_, pos_ = 0;
  bool little_ = true;
};

std::string FormatPrimitive(const std::string& p, uint64_t raw) {
  char buf[40];
  if (p == "double") {
    double d;
    std::memcpy(&d, &raw, 8);
    std::snprintf(buf, sizeof buf, "%.17g", d);
  } else if (p == "float") {
    float f;
    const uint32_t r32 = static_cast<uint32_t>(raw);
    std::memcpy(&f, &r32, 4);
    std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(f));
  } else if (p == "boolean") {
    return raw ? "true" : "false";
  } else if (p.rfind("unsigned", 0) == 0 || p == "octet" || p.rfind("uint", 0) == 0) {
    std::snprintf(buf, sizeof buf, "%llu", static_cast<unsigned long long>(raw));
  } else if (p == "char") {
    return std::string(1, static_cast<char>(raw));
  } else {   // signed: sign-extend from its size
    const size_t n = PrimitiveSize(p);
    int64_t v = static_cast<int64_t>(raw << (64 - 8 * n)) >> (64 - 8 * n);
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(v));
  }
  return buf;
}

class Decoder {
 public:
  Decoder(const std::map<std::string, IdlStruct>& structs, const std::map<std::string, std::vector<std::string>>& enums,
          CdrReader& in, std::vector<FlatValue>& out)
      : structs_(structs), enums_(enums), in_(in), out_(out) {}

  void Struct(const IdlStruct& st, const std::string& prefix, int depth) {
    if (depth > 16) throw IdlError("type " + st.name + " nests deeper than 16 levels");
    Tick(prefix);
    for (const auto& m : st.members) {
      const std::string col = prefix + m.name;
      if (m.array_length > 0) {
        for (int i = 0; i < m.array_length; ++i) Value(m.type, col + "[" + std::to_string(i) + "]", m.unit, depth);
      } else {
        Value(m.type, col, m.unit, depth);
      }
    }
  }

 private:
  void Value(const IdlType& t, const std::string& col, const std::string& unit, int depth) {
    switch (t.kind) {
      case IdlType::kPrimitive: {
        const uint64_t raw = in_.Unsigned(PrimitiveSize(t.name), col);
        Emit({col, unit, FormatPrimitive(t.name, raw)});
        return;
      }
      case IdlType::kString: {
        const uint64_t n = in_.Unsigned(4, col + " (length)");
        if (t.bound > 0 && n > static_cast<uint64_t>(t.bound) + 1) {
          throw IdlError(col + ": string of " + std::to_string(n) + " bytes exceeds its bound " + std::to_string(t.bound));
        }
        std::string s = in_.Bytes(n, col);
        if (!s.empty() && s.back() == '\0') s.pop_back();
        Emit({col, unit, s});
        return;
      }
      case IdlType::kSequence: {
        const uint64_t n = in_.Unsigned(4, col + " (count)");
        if (t.bound > 0 && n > static_cast<uint64_t>(t.bound)) {
          throw IdlError(col + ": sequence of " + std::to_string(n) + " elements exceeds its bound " +
                         std::to_string(t.bound));
        }
        if (t.bound == 0 && n > (1u << 24)) throw IdlError(col + ": implausible sequence count " + std::to_string(n));
        if (depth > kMaxIdlDepth) throw IdlError(col + ": nests deeper than " + std::to_string(kMaxIdlDepth) + " levels");
        for (uint64_t i = 0; i < n; ++i) Value(*t.element, col + "[" + std::to_string(i) + "]", unit, depth + 1);
        return;
      }
      case IdlType::kNamed: {
        auto e = enums_.find(t.name);
        if (e != enums_.end()) {
          const uint64_t v = in_.Unsigned(4, col);
          Emit({col, unit, v < e->second.size() ? e->second[v] : std::to_string(v)});
          return;
        }
        auto s = structs_.find(t.name);
        if (s == structs_.end()) throw IdlError(col + ": type '" + t.name + "' is not defined in the IDL");
        Struct(s->second, col + ".", depth + 1);
        return;
      }
    }
  }

  // Every value and struct visited counts against one budget: a crafted payload (a 16 MB octet sequence)
  // or type (an array of a billion empty structs) ends with an error, not with gigabytes or hours.
  void Tick(const std::string& col) {
    if (++work_ > kMaxIdlDecodedValues) {
      throw IdlError(col + ": more than " + std::to_string(kMaxIdlDecodedValues) + " values in one sample");
    }
  }
  void Emit(FlatValue v) {
    Tick(v.column);
    out_.push_back(std::move(v));
  }

  const std::map<std::string, IdlStruct>& structs_;
  const std::map<std::string, std::vector<std::string>>& enums_;
  CdrReader& in_;
  std::vector<FlatValue>& out_;
  uint64_t work_ = 0;
};

}  // namespace

IdlSchema IdlSchema::Parse(const std::string& idl_text) {
  if (idl_text.size() > kMaxIdlBytes) {
    throw IdlError("IDL of " + std::to_string(idl_text.size()) + " bytes: at most " + std::to_string(kMaxIdlBytes));
  }
  IdlSchema s;
  const Lexed lx = Lex(idl_text);
  Parser(lx).File(s.structs_, s.enums_, s.enum_scopes_);
  // Every named member type must exist.
  for (const auto& [name, st] : s.structs_) {
    for (const auto& m : st.members) {
      const IdlType* t = &m.type;
      while (t->kind == IdlType::kSequence) t = t->element.get();
      if (t->kind == IdlType::kNamed && !s.structs_.count(t->name) && !s.enums_.count(t->name)) {
        throw IdlError("IDL: member " + name + "." + m.name + " has the undefined type '" + t->name + "'");
      }
    }
  }
  return s;
}

std::string IdlSchema::Plain(const std::string& name) {
  const auto colon = name.rfind(':');
  return colon == std::string::npos ? name : name.substr(colon + 1);
}

const IdlStruct* IdlSchema::FindStruct(const std::string& name) const {
  auto it = structs_.find(Plain(name));
  return it == structs_.end() ? nullptr : &it->second;
}

std::vector<FlatValue> IdlSchema::Decode(const std::string& type_name, const uint8_t* data, size_t size) const {
  const IdlStruct* st = FindStruct(type_name);
  if (!st) throw IdlError("type '" + type_name + "' is not defined in the recording's IDL");
  CdrReader in(data, size);
  std::vector<FlatValue> out;
  Decoder(structs_, enums_, in, out).Struct(*st, "", 0);
  const size_t left = size - 4 - in.offset();
  if (left > 3) {   // up to 3 bytes of padding may follow; more means the IDL does not describe the payload
    throw IdlError("type '" + type_name + "': " + std::to_string(left) +
                   " bytes left over after the last field: the payload does not match the IDL");
  }
  return out;
}

std::string IdlSchema::UnitFromName(const std::string& name) {
  static const std::pair<const char*, const char*> kSuffixes[] = {
      {"_ns", "ns"},     {"_us", "us"},   {"_ms", "ms"},         {"_s", "s"},     {"_degps", "deg/s"},
      {"_deg", "deg"},   {"_arcmin", "arcmin"}, {"_arcsec", "arcsec"}, {"_km", "km"}, {"_kmps", "km/s"},
      {"_mps", "m/s"},   {"_kg", "kg"},   {"_Am2", "A m^2"},     {"_nT", "nT"},   {"_W", "W"},
      {"_Hz", "Hz"},     {"_rpm", "rpm"}, {"_days", "d"},        {"_h", "h"}};
  for (const auto& [suffix, unit] : kSuffixes) {
    const size_t n = std::strlen(suffix);
    if (name.size() > n && name.compare(name.size() - n, n, suffix) == 0) return unit;
  }
  return "";
}

}  // namespace satsim::recorder

namespace satsim::recorder {

namespace {

std::string TypeText(const IdlType& t) {
  switch (t.kind) {
    case IdlType::kString:
      return t.bound > 0 ? "string<" + std::to_string(t.bound) + ">" : "string";
    case IdlType::kSequence:
      return "sequence<" + TypeText(*t.element) + (t.bound > 0 ? ", " + std::to_string(t.bound) : "") + ">";
    default:
      return t.name;
  }
}

// "module a { module b { " and its closing "}; }; " for a scope "a::b".
std::pair<std::string, std::string> ModuleWrap(const std::string& scope) {
  std::string open, close;
  size_t start = 0;
  while (!scope.empty() && start <= scope.size()) {
    const size_t end = scope.find("::", start);
    open += "module " + scope.substr(start, end == std::string::npos ? std::string::npos : end - start) + " {\n";
    close += "};\n";
    if (end == std::string::npos) break;
    start = end + 2;
  }
  return {open, close};
}

}  // namespace

std::string IdlSchema::ScopedName(const std::string& type_name) const {
  const IdlStruct* st = FindStruct(type_name);
  if (!st) throw IdlError("type '" + type_name + "' is not defined in the IDL");
  return st->scope.empty() ? st->name : st->scope + "::" + st->name;
}

std::string IdlSchema::SelfContainedIdl(const std::string& type_name) const {
  if (!FindStruct(type_name)) throw IdlError("type '" + type_name + "' is not defined in the IDL");
  // Depth first, each definition after the ones it references (the IDL has no recursive types: a
  // definition being written is marked first, so a crafted cycle ends); (scope, text) in that order.
  std::vector<std::pair<std::string, std::string>> defs;
  std::set<std::string> done;
  const std::function<void(const std::string&)> emit = [&](const std::string& name) {
    if (!done.insert(name).second) return;
    if (const auto e = enums_.find(name); e != enums_.end()) {
      std::string text = "enum " + name + " {";
      for (size_t i = 0; i < e->second.size(); ++i) text += (i ? ", " : " ") + e->second[i];
      defs.emplace_back(enum_scopes_.count(name) ? enum_scopes_.at(name) : "", text + " };\n");
      return;
    }
    const IdlStruct& st = structs_.at(name);
    for (const auto& m : st.members) {
      const IdlType* t = &m.type;
      while (t->kind == IdlType::kSequence) t = t->element.get();
      if (t->kind == IdlType::kNamed) emit(t->name);
    }
    std::string text = "struct " + st.name + " {\n";
    for (const auto& m : st.members) {
      text += std::string("  ") + (m.key ? "@key " : "") + TypeText(m.type) + " " + m.name +
              (m.array_length > 0 ? "[" + std::to_string(m.array_length) + "]" : "") + ";\n";
    }
    defs.emplace_back(st.scope, text + "};\n");
  };
  emit(Plain(type_name));
  // Consecutive definitions of one scope share one module block (every satsim type: one block).
  std::string out;
  for (size_t i = 0; i < defs.size();) {
    const auto [open, close] = ModuleWrap(defs[i].first);
    out += open;
    size_t j = i;
    for (; j < defs.size() && defs[j].first == defs[i].first; ++j) out += defs[j].second;
    out += close;
    i = j;
  }
  return out;
}

}  // namespace satsim::recorder
