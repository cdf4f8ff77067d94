#include "dmoe/core/utf8.h"

#include <gtest/gtest.h>

#include <string>
#include <string_view>

#include "dmoe/core/py_json.h"

namespace dmoe {
namespace {

using namespace std::literals;

TEST(Utf8, DecodesAndRefusesWhatRfc3629Forbids) {
  char32_t cp = 0;
  EXPECT_EQ(utf8_decode("A", 0, cp), 1u);
  EXPECT_EQ(cp, U'A');
  EXPECT_EQ(utf8_decode("\xC3\xA9", 0, cp), 2u);
  EXPECT_EQ(cp, U'\u00E9');
  EXPECT_EQ(utf8_decode("\xE2\x82\xAC", 0, cp), 3u);
  EXPECT_EQ(cp, U'\u20AC');
  EXPECT_EQ(utf8_decode("\xF0\x9F\x98\x80", 0, cp), 4u);
  EXPECT_EQ(cp, U'\U0001F600');
  for (std::string_view bad : {"\xC0\x80"sv, "\xE0\x80\x80"sv, "\xED\xA0\x80"sv, "\xF4\x90\x80\x80"sv,
                               "\xC3\x28"sv, "\xE2\x82"sv, "\x80"sv, "\xFF"sv})
    EXPECT_EQ(utf8_decode(bad, 0, cp), 0u) << testing::PrintToString(std::string(bad));
  EXPECT_TRUE(utf8_valid("plain \xC3\xA9 \xF0\x9F\x98\x80"));
  EXPECT_FALSE(utf8_valid("cut \xF0\x9F\x98"));
  EXPECT_TRUE(utf8_valid(""));
}

TEST(Utf8, NextReplacesEachBadByte) {
  const std::string s = "a\xED\xA0\x80\xC3\xA9";
  std::size_t i = 0;
  EXPECT_EQ(utf8_next(s, i), U'a');
  EXPECT_EQ(utf8_next(s, i), kReplacementChar);
  EXPECT_EQ(utf8_next(s, i), kReplacementChar);
  EXPECT_EQ(utf8_next(s, i), kReplacementChar);
  EXPECT_EQ(utf8_next(s, i), U'\u00E9');
  EXPECT_EQ(i, s.size());
  // The Python-JSON writer escapes through it (ensure_ascii, surrogate pairs above U+FFFF).
  std::string out;
  append_py_string(out, "\xC3\xA9\xF0\x9F\x98\x80\xFF");
  EXPECT_EQ(out, "\"\\u00e9\\ud83d\\ude00\\ufffd\"");
}

}  // namespace
}  // namespace dmoe
