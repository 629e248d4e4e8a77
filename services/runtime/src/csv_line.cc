#include "satsim/runtime/csv_line.h"

#include <charconv>
#include <stdexcept>

namespace satsim::runtime {
namespace {

template <class... Args>
void Append(std::string& s, Args... args) {
  char buf[400];   // (%.17g of a double needs 24; %.Pf of 1e308 with P <= 17: 327)
  const auto r = std::to_chars(buf, buf + sizeof buf, args...);
  if (r.ec != std::errc()) throw std::logic_error("CsvLine: a number longer than its buffer");
  s.append(buf, r.ptr);
}

}  // namespace

void CsvLine::Separate() {
  if (ended_) {
    s_.clear();
    ended_ = false;
  } else if (!s_.empty()) {
    s_ += ',';
  }
}

CsvLine& CsvLine::Int(long long v) {
  Separate();
  Append(s_, v);
  return *this;
}

CsvLine& CsvLine::Uint(unsigned long long v) {
  Separate();
  Append(s_, v);
  return *this;
}

CsvLine& CsvLine::General(double v, int precision) {
  Separate();
  Append(s_, v, std::chars_format::general, precision);
  return *this;
}

CsvLine& CsvLine::Fixed(double v, int precision) {
  if (precision > 17) throw std::logic_error("CsvLine::Fixed: at most 17 digits");
  Separate();
  Append(s_, v, std::chars_format::fixed, precision);
  return *this;
}

CsvLine& CsvLine::Scientific(double v, int precision) {
  Separate();
  Append(s_, v, std::chars_format::scientific, precision);
  return *this;
}

CsvLine& CsvLine::Text(std::string_view text) {
  Separate();
  s_ += text;
  return *this;
}

std::string_view CsvLine::End() {
  if (ended_) s_.clear();
  s_ += '\n';
  ended_ = true;
  return s_;
}

}  // namespace satsim::runtime
