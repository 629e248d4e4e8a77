// One line of a CSV file, built without printf (issue 24): a run in one process spent a quarter of its time
// in glibc's printf of doubles (truth.csv's %.17g, the evaluators' %.6f and %.6e). std::to_chars with a
// precision writes exactly what printf's %.Pg, %.Pf and %.Pe write in the "C" locale (the C++17 standard
// defines it so: [charconv.to.chars]), several times faster; the files stay byte for byte the same
// (CsvLine.* tests it against snprintf on edge cases and 200,000 random values).
#pragma once

#include <string>
#include <string_view>

namespace satsim::runtime {

class CsvLine {
 public:
  CsvLine& Int(long long v);
  CsvLine& Uint(unsigned long long v);
  CsvLine& General(double v, int precision);      // printf's %.{precision}g
  CsvLine& Fixed(double v, int precision);        // %.{precision}f
  CsvLine& Scientific(double v, int precision);   // %.{precision}e
  CsvLine& Text(std::string_view text);
  // The line with its '\n'; the next field starts a new line.
  std::string_view End();

 private:
  void Separate();
  std::string s_;
  bool ended_ = false;
};

}  // namespace satsim::runtime
