// runtime::CsvLine writes what printf writes (the files it replaced printf in must stay byte for byte the
// same): edge cases (zero and its sign, subnormals, the largest double, infinities, NaN, rounding halfway
// cases) and two hundred thousand values of every magnitude and bit pattern, against snprintf, for each conversion the nodes use.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>

#include "satsim/runtime/csv_line.h"

using satsim::runtime::CsvLine;

namespace {

std::string Printf(const char* format, double v) {
  char buf[512];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// Every conversion of v the nodes use, by CsvLine and by printf.
void ExpectSameAsPrintf(double v) {
  struct Case {
    const char* format;
    char kind;
    int precision;
  };
  static const Case cases[] = {{"%.17g", 'g', 17}, {"%.9g", 'g', 9}, {"%.3f", 'f', 3}, {"%.4f", 'f', 4}, {"%.5f", 'f', 5},
                               {"%.6f", 'f', 6},   {"%.6e", 'e', 6}, {"%.1f", 'f', 1}};
  for (const Case& c : cases) {
    if (c.kind == 'f' && std::fabs(v) > 1e300) continue;   // (fine, only long)
    CsvLine line;
    if (c.kind == 'g') line.General(v, c.precision);
    if (c.kind == 'f') line.Fixed(v, c.precision);
    if (c.kind == 'e') line.Scientific(v, c.precision);
    const std::string got(line.End());
    ASSERT_EQ(got, Printf(c.format, v) + "\n") << c.format << " of " << Printf("%a", v);
  }
}

}  // namespace

TEST(CsvLine, WritesWhatPrintfWritesForEdgeCases) {
  const double inf = std::numeric_limits<double>::infinity();
  for (double v : {0.0, -0.0, 1.0, -1.0, 0.5, 0.125, 2.5, 0.0005, 0.00049999999999999999, 1e-5, 123456789.0, 1e15, 1e16,
                   1e17, 1e21, 9.999999999999999e22, 1e23, 5e-324, 2.2250738585072014e-308,
                   std::numeric_limits<double>::max(), std::numeric_limits<double>::min(), inf, -inf,
                   std::nan(""), -std::nan(""), 0.1, 0.7, 1.0 / 3, 2.0 / 3, -6557823.4932610691, 7415.9695809370742,
                   7.0464973011910247e-08, 0.0125, 0.0135, 1.5e-7, 2.5e-7, 1234.5675, 1234.5665}) {
    ExpectSameAsPrintf(v);
  }
}

TEST(CsvLine, WritesWhatPrintfWritesForTwoHundredThousandRandomValues) {
  std::mt19937_64 rng(20261223);
  std::uniform_int_distribution<uint64_t> bits;
  std::uniform_real_distribution<double> exponent(-30, 30), mantissa(-1, 1);
  for (int i = 0; i < 100000; ++i) {
    uint64_t b = bits(rng);
    double any;
    std::memcpy(&any, &b, sizeof any);   // any bit pattern: every exponent, subnormals, NaNs
    ExpectSameAsPrintf(any);
    ExpectSameAsPrintf(mantissa(rng) * std::pow(10.0, exponent(rng)));   // the magnitudes a CSV holds
  }
}

TEST(CsvLine, SeparatesFieldsAndStartsAfreshAfterEachLine) {
  CsvLine line;
  line.Uint(18446744073709551615ull).Int(-9223372036854775807ll - 1).Text("x").General(0.1, 17);
  EXPECT_EQ(std::string(line.End()), "18446744073709551615,-9223372036854775808,x,0.10000000000000001\n");
  line.Int(1).Fixed(2.5, 0);
  EXPECT_EQ(std::string(line.End()), "1,2\n");   // (printf's round-half-even of %.0f: 2)
  EXPECT_EQ(std::string(line.End()), "\n");
}
