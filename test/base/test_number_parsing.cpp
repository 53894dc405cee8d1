// parseNumbers, the tokenizer of every text parser (poses, times, calib): what a token may be
// (file_io.h), and what changed with std::from_chars (issue 9): no dependence on the C locale,
// an embedded NUL is a bad token (strtod stopped there and ignored the rest of the line).
#include <gtest/gtest.h>

#include <clocale>
#include <cmath>

#include "pcl_pwclo/util/file_io.h"

using pcl_pwclo::parseNumbers;

TEST(NumberParsing, TokensThatParse) {
  std::vector<double> v;
  ASSERT_TRUE(parseNumbers(" 1 -2.5\t+3e2 \r\n", v));
  EXPECT_EQ(v, (std::vector<double>{1.0, -2.5, 300.0}));
  ASSERT_TRUE(parseNumbers("nan inf -inf 1e-310", v));  // callers reject NaN / Inf themselves
  ASSERT_EQ(v.size(), 4u);
  EXPECT_TRUE(std::isnan(v[0]));
  EXPECT_EQ(v[1], INFINITY);
  EXPECT_EQ(v[2], -INFINITY);
  EXPECT_GT(v[3], 0.0);                                 // a subnormal, kept
  ASSERT_TRUE(parseNumbers("1e400 -1e400 1e-400", v));  // out of range: +-Inf and 0, as strtod
  EXPECT_EQ(v, (std::vector<double>{INFINITY, -INFINITY, 0.0}));
  ASSERT_TRUE(parseNumbers("", v));
  EXPECT_TRUE(v.empty());
}

TEST(NumberParsing, TokensThatDoNot) {
  std::vector<double> v;
  const std::vector<std::string> bad_lines = {"1,5",  "1.5x",      "+-1", "+",  "-",
                                              "0x10", "1 2 three", "--1", "1e", std::string("1 2\0 3", 6)};
  for (const std::string& bad : bad_lines) {
    EXPECT_FALSE(parseNumbers(bad, v)) << "'" << bad << "'";
  }
}

// A host program that switched LC_NUMERIC to a decimal-comma locale: "1.5" is still 1.5 (strtod
// would have read 1 and then failed at '.'). Uses the first such locale installed, else only
// checks that the C locale's answer is the answer.
TEST(NumberParsing, IndependentOfTheCLocale) {
  const char* previous = std::setlocale(LC_NUMERIC, nullptr);
  const std::string saved = previous ? previous : "C";
  bool switched = false;
  for (const char* name : {"de_DE.UTF-8", "de_DE.utf8", "fr_FR.UTF-8", "ru_RU.UTF-8"}) {
    if (std::setlocale(LC_NUMERIC, name)) {
      switched = true;
      break;
    }
  }
  std::vector<double> v;
  const bool ok = parseNumbers("1.5 -0.25", v);
  std::setlocale(LC_NUMERIC, saved.c_str());
  ASSERT_TRUE(ok);
  EXPECT_EQ(v, (std::vector<double>{1.5, -0.25}));
  RecordProperty("decimal_comma_locale_tried", switched ? "yes" : "no (none installed)");
}
