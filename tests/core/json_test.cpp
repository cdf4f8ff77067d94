#include "dmoe/core/json.h"

#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "test_support.h"

namespace dmoe::json {
namespace {

Document parse(const std::string& text, const ParseOptions& opt = {}) {
  return Document::parse(text, "test.json", opt);
}

// Parses `text`, expects a data error; returns it for further checks.
Error parse_error(const std::string& text, const ParseOptions& opt = {}) {
  try {
    parse(text, opt);
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no error for: " << text;
  return Error(ExitCode::kOk, "", "", "");
}

void expect_bad(const std::string& text, const std::string& where, const std::string& what_part) {
  SCOPED_TRACE(text);
  const Error e = parse_error(text);
  EXPECT_EQ(e.code(), ExitCode::kDataErr);
  EXPECT_EQ(e.file(), "test.json");
  EXPECT_EQ(e.field(), where);
  EXPECT_NE(e.message().find(what_part), std::string::npos) << e.message();
  EXPECT_NE(std::string(e.what()).find("test.json: " + where), std::string::npos) << e.what();
}

TEST(JsonTest, ParsesAllValueKinds) {
  Document d = parse(R"( {"a": 1, "b": [true, false, null], "c": "hi", "d": {"e": -2.5}, "f": [], "g": {}} )");
  Value r = d.root();
  ASSERT_TRUE(r.is_object());
  EXPECT_EQ(r.size(), 6u);
  EXPECT_EQ(r.key_at(0), "a");
  EXPECT_TRUE(r.value_at(0).is_integer());
  EXPECT_EQ(r.find("a").as_int64(), 1);
  Value b = r.find("b");
  ASSERT_TRUE(b.is_array());
  ASSERT_EQ(b.size(), 3u);
  EXPECT_TRUE(b.at(0).is_bool());
  EXPECT_TRUE(b.at(0).as_bool());
  EXPECT_FALSE(b.at(1).as_bool());
  EXPECT_TRUE(b.at(2).is_null());
  EXPECT_EQ(r.find("c").as_string(), "hi");
  EXPECT_DOUBLE_EQ(r.find("d").find("e").as_double(), -2.5);
  EXPECT_FALSE(r.find("d").find("e").is_integer());
  EXPECT_TRUE(r.find("f").is_array());
  EXPECT_EQ(r.find("f").size(), 0u);
  EXPECT_TRUE(r.find("g").is_object());
  EXPECT_EQ(r.find("g").size(), 0u);
  EXPECT_FALSE(r.find("zzz").valid());
  EXPECT_FALSE(r.find("a").find("x").valid());  // find on a non-object
  EXPECT_EQ(d.node_count(), 1u + 12u + 3u + 2u);  // root + 6 keys/values + b's 3 + d's key/value
}

TEST(JsonTest, FindReturnsFirstDuplicateKey) {
  Document d = parse(R"({"k": 1, "k": 2})");
  EXPECT_EQ(d.root().find("k").as_int64(), 1);
  EXPECT_EQ(d.root().size(), 2u);
}

TEST(JsonTest, ScalarRoots) {
  EXPECT_EQ(parse("42").root().as_int64(), 42);
  EXPECT_EQ(parse("\"x\"").root().as_string(), "x");
  EXPECT_TRUE(parse(" null ").root().is_null());
  EXPECT_TRUE(parse("true").root().as_bool());
}

TEST(JsonTest, PythonNanAndInfinity) {
  Document d = parse(R"({"brake": NaN, "a": Infinity, "b": -Infinity, "c": [NaN,-Infinity]})");
  Value r = d.root();
  ASSERT_TRUE(r.find("brake").is_number());
  EXPECT_TRUE(std::isnan(r.find("brake").as_double()));
  EXPECT_FALSE(r.find("brake").is_integer());
  EXPECT_EQ(r.find("a").as_double(), std::numeric_limits<double>::infinity());
  EXPECT_EQ(r.find("b").as_double(), -std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(r.find("c").at(0).as_double()));
  EXPECT_EQ(r.find("c").at(1).as_double(), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(r.find("brake").as_int64(), 0);  // saturating, never UB
  EXPECT_EQ(r.find("a").as_int64(), std::numeric_limits<std::int64_t>::max());
}

TEST(JsonTest, NumbersAreExact) {
  Document d = parse(
      "[0, -0, 9007199254740993, 9223372036854775807, -9223372036854775808, 9223372036854775808,"
      " 123456789012345678901234567890, 1e3, 1E+3, 2.5e-3, -0.0, 0.1, 94.33071899414062,"
      " 1142.5184053936916, 1.7976931348623157e308, 5e-324, 1e400, -1e400, 1e-400, 123456789012345678]");
  Value a = d.root();
  ASSERT_EQ(a.size(), 20u);
  EXPECT_TRUE(a.at(0).is_integer());
  EXPECT_EQ(a.at(0).as_int64(), 0);
  EXPECT_TRUE(a.at(1).is_integer());  // Python: json.loads("-0") == 0 (an int)
  EXPECT_EQ(a.at(1).as_int64(), 0);
  EXPECT_EQ(a.at(2).as_int64(), 9007199254740993);  // not representable as a double
  EXPECT_EQ(a.at(3).as_int64(), std::numeric_limits<std::int64_t>::max());
  EXPECT_EQ(a.at(4).as_int64(), std::numeric_limits<std::int64_t>::min());
  EXPECT_FALSE(a.at(5).is_integer());  // beyond int64: a double
  EXPECT_EQ(a.at(5).as_double(), 9223372036854775808.0);
  EXPECT_DOUBLE_EQ(a.at(6).as_double(), 1.2345678901234568e29);
  EXPECT_FALSE(a.at(7).is_integer());
  EXPECT_EQ(a.at(7).as_double(), 1000.0);
  EXPECT_EQ(a.at(8).as_double(), 1000.0);
  EXPECT_EQ(a.at(9).as_double(), 2.5e-3);
  EXPECT_EQ(a.at(10).as_double(), 0.0);
  EXPECT_TRUE(std::signbit(a.at(10).as_double()));
  EXPECT_EQ(a.at(11).as_double(), 0.1);
  EXPECT_EQ(a.at(12).as_double(), 94.33071899414062);
  EXPECT_EQ(a.at(13).as_double(), 1142.5184053936916);
  EXPECT_EQ(a.at(14).as_double(), std::numeric_limits<double>::max());
  EXPECT_EQ(a.at(15).as_double(), std::numeric_limits<double>::denorm_min());
  EXPECT_EQ(a.at(16).as_double(), std::numeric_limits<double>::infinity());  // as Python's float()
  EXPECT_EQ(a.at(17).as_double(), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(a.at(18).as_double(), 0.0);
  EXPECT_EQ(a.at(19).as_int64(), 123456789012345678);
  EXPECT_EQ(a.at(12).as_int64(), 94);  // truncation of a non-integer
}

// Every fast path (Clinger, x87 extended, SWAR digit scanning) must agree
// bit for bit with std::from_chars, the correctly rounded reference.
TEST(JsonTest, NumbersMatchFromCharsBitForBit) {
  std::mt19937_64 rng(12345);
  std::vector<std::string> numbers;
  char buf[64];
  // Shortest round-trip reprs of random doubles and of float32 values (the
  // bulk of anno files), plus fixed notation like Python's repr for small exponents.
  for (int i = 0; i < 20000; ++i) {
    const double mag = std::pow(10.0, std::uniform_real_distribution<double>(-25, 25)(rng));
    const double d = (rng() & 1 ? -mag : mag) * std::uniform_real_distribution<double>(1, 10)(rng);
    auto r = std::to_chars(buf, buf + sizeof buf, d);
    numbers.emplace_back(buf, r.ptr);
    const float f = static_cast<float>(d);
    r = std::to_chars(buf, buf + sizeof buf, static_cast<double>(f), std::chars_format::fixed);
    if (r.ec == std::errc() && r.ptr - buf < 40) numbers.emplace_back(buf, r.ptr);
    r = std::to_chars(buf, buf + sizeof buf, static_cast<double>(f));
    numbers.emplace_back(buf, r.ptr);
  }
  // Random digit strings of 1..20 digits with a point and an exponent, and
  // near-halfway cases: 17 significant digits ending in 5 or 49999/50001.
  for (int i = 0; i < 20000; ++i) {
    std::string digits;
    const int nd = 1 + static_cast<int>(rng() % 20);
    for (int k = 0; k < nd; ++k) digits += static_cast<char>('0' + rng() % 10);
    if (digits[0] == '0') digits[0] = '1';
    const int point = static_cast<int>(rng() % (nd + 1));
    std::string s = digits.substr(0, point == 0 ? 1 : point);
    if (point < nd) {
      s += '.';
      s += digits.substr(point == 0 ? 1 : point);
    }
    if (s.back() == '.') s += '0';
    if (rng() % 3 == 0) {
      s += 'e';
      s += std::to_string(static_cast<int>(rng() % 90) - 60);
    }
    numbers.push_back(s);
  }
  for (int i = 0; i < 20000; ++i) {
    const double d = std::pow(10.0, std::uniform_real_distribution<double>(-36, 18)(rng));
    const double next = std::nextafter(d, 1e300);
    // Decimals of 17..19 digits at (or within an ulp of) the midpoint of two
    // doubles: the hard cases for the extended-precision path.
    const long double mid = (static_cast<long double>(d) + static_cast<long double>(next)) / 2;
    for (const char* fmt : {"%.19Lg", "%.18Lg", "%.17Lg", "%.25Lg"}) {
      std::snprintf(buf, sizeof buf, fmt, mid);
      numbers.emplace_back(buf);
    }
    std::snprintf(buf, sizeof buf, "%.17g", d);
    numbers.emplace_back(buf);
  }
  // Leading zeros do not count against the 19-digit fast paths.
  for (const char* n : {"0.0006307855364866555", "-0.00000000000000000001234567890123456789", "0.1234567890123456789",
                        "0.01234567890123456789", "9999999999999999999.0", "0.9999999999999999999e-40",
                        "18446744073709551615.5", "1.8446744073709551615", "6.123233995736766e-17"}) {
    numbers.emplace_back(n);
  }
  std::string text = "[";
  for (std::size_t i = 0; i < numbers.size(); ++i) {
    if (i) text += ",\n  ";
    text += numbers[i];
  }
  text += "]";
  Document doc = parse(text);
  ASSERT_EQ(doc.root().size(), numbers.size());
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < numbers.size(); ++i) {
    double want = 0;
    const std::string& s = numbers[i];
    const auto r = std::from_chars(s.data(), s.data() + s.size(), want);
    ASSERT_EQ(r.ec, std::errc()) << s;
    const double got = doc.root().at(i).as_double();
    std::uint64_t a, b;
    std::memcpy(&a, &got, 8);
    std::memcpy(&b, &want, 8);
    if (a != b && ++mismatches < 10) ADD_FAILURE() << s << ": got " << got << " want " << want;
  }
  EXPECT_EQ(mismatches, 0u);
}

TEST(JsonTest, StringEscapesAndUtf8) {
  Document d = parse(R"(["a\"b\\c\/d\b\f\n\r\t", "\u00e9\u20ac", "\ud83d\ude00", "é€😀 raw", "\u0000x", ""])");
  Value a = d.root();
  EXPECT_EQ(a.at(0).as_string(), "a\"b\\c/d\b\f\n\r\t");
  EXPECT_EQ(a.at(1).as_string(), "\xc3\xa9\xe2\x82\xac");
  EXPECT_EQ(a.at(2).as_string(), "\xf0\x9f\x98\x80");
  EXPECT_EQ(a.at(3).as_string(), "é€😀 raw");
  EXPECT_EQ(a.at(4).as_string(), std::string("\0x", 2));
  EXPECT_EQ(a.at(5).as_string(), "");
}

TEST(JsonTest, LongStringsAndKeys) {
  const std::string long_str(1000, 'x');
  Document d = parse("{\"" + long_str + "\": \"" + long_str + "\\n" + long_str + "\"}");
  EXPECT_EQ(d.root().key_at(0), long_str);
  EXPECT_EQ(d.root().find(long_str).as_string(), long_str + "\n" + long_str);
}

TEST(JsonTest, BadInputsGiveLineAndColumn) {
  expect_bad("", "line 1 column 1", "empty document");
  expect_bad("   \n  ", "line 2 column 3", "empty document");
  expect_bad("[1, 2,]", "line 1 column 7", "trailing comma");
  expect_bad("{\"a\": 1,\n }", "line 2 column 2", "trailing comma");
  expect_bad("[1 // c\n]", "line 1 column 4", "comments are not allowed");
  expect_bad("/* c */ 1", "line 1 column 1", "comments are not allowed");
  expect_bad("{'a': 1}", "line 1 column 2", "double quotes");
  expect_bad("{\"a\" 1}", "line 1 column 6", "':'");
  expect_bad("{1: 2}", "line 1 column 2", "string key");
  expect_bad("[1 2]", "line 1 column 4", "',' or ']'");
  expect_bad("{\"a\": 1 \"b\": 2}", "line 1 column 9", "',' or '}'");
  expect_bad("[1, 2", "line 1 column 6", "unexpected end of input");
  expect_bad("{\"a\": ", "line 1 column 7", "unexpected end of input");
  expect_bad("[\"abc", "line 1 column 6", "unterminated string");
  expect_bad("[\"ab\\", "line 1 column 5", "unterminated string");
  expect_bad("[\"a\tb\"]", "line 1 column 4", "control character U+0009");
  expect_bad("[\"a\nb\"]", "line 1 column 4", "control character U+000A");
  expect_bad("[\"a\\x\"]", "line 1 column 4", "invalid escape '\\x'");
  expect_bad("[\"\\u12G4\"]", "line 1 column 3", "invalid \\u escape");
  expect_bad("[\"\\ud800\"]", "line 1 column 3", "unpaired high surrogate");
  expect_bad("[\"\\ud800\\u0041\"]", "line 1 column 3", "unpaired high surrogate");
  expect_bad("[\"\\udc00\"]", "line 1 column 3", "unpaired low surrogate");
  expect_bad("[01]", "line 1 column 2", "leading zeros");
  expect_bad("[1.]", "line 1 column 4", "after '.'");
  expect_bad("[.5]", "line 1 column 2", "unexpected character '.'");
  expect_bad("[1e]", "line 1 column 4", "exponent");
  expect_bad("[-]", "line 1 column 2", "expected a digit");
  expect_bad("[+1]", "line 1 column 2", "unexpected character '+'");
  expect_bad("[0x10]", "line 1 column 3", "',' or ']'");
  expect_bad("[tru]", "line 1 column 2", "a value");
  expect_bad("[nan]", "line 1 column 2", "a value");
  expect_bad("[-inf]", "line 1 column 2", "expected a digit");
  expect_bad("[-Inf]", "line 1 column 2", "-Infinity");
  expect_bad("[infinity]", "line 1 column 2", "a value");
  expect_bad("{} {}", "line 1 column 4", "end of input after the JSON value");
  expect_bad("1 2", "line 1 column 3", "end of input after the JSON value");
  expect_bad(std::string("[1]\0", 4), "line 1 column 4", "byte 0x00");
  expect_bad("\xef\xbb\xbf[1]", "line 1 column 1", "byte 0xef");
  expect_bad("{\n  \"a\": [\n    1,\n    x\n  ]\n}", "line 4 column 5", "unexpected character 'x'");
}

TEST(JsonTest, WhitespaceRunsOfEveryLength) {
  const std::string ws_chars = " \n\r\t";
  for (int n = 0; n < 40; ++n) {
    std::string ws;
    for (int i = 0; i < n; ++i) ws += ws_chars[static_cast<std::size_t>((i * 7 + n) % 4)];
    SCOPED_TRACE(n);
    Document d = parse(ws + "[" + ws + "1" + ws + "," + ws + "{" + ws + "\"k\"" + ws + ":" + ws + "2" + ws + "}" + ws +
                       "]" + ws);
    ASSERT_EQ(d.root().size(), 2u);
    EXPECT_EQ(d.root().at(0).as_int64(), 1);
    EXPECT_EQ(d.root().at(1).find("k").as_int64(), 2);
    // A non-whitespace byte right after a long run must not be skipped.
    EXPECT_EQ(parse_error("[1" + ws + "x]").code(), ExitCode::kDataErr);
    EXPECT_EQ(parse_error("[1" + ws + "\f]").code(), ExitCode::kDataErr);  // form feed is not JSON whitespace
  }
}

TEST(JsonTest, DepthIsBounded) {
  const int depth = 300;
  const std::string deep = std::string(depth, '[') + std::string(depth, ']');
  const Error e = parse_error(deep);  // default max_depth 256
  EXPECT_EQ(e.code(), ExitCode::kDataErr);
  EXPECT_EQ(e.field(), "line 1 column 257");
  EXPECT_NE(e.message().find("nesting deeper than 256"), std::string::npos);
  // Exactly at the bound is fine; objects count too.
  ParseOptions opt;
  opt.max_depth = depth;
  EXPECT_TRUE(parse(deep, opt).root().is_array());
  std::string objs;
  for (int i = 0; i < 10; ++i) objs += "{\"a\":";
  objs += "1" + std::string(10, '}');
  opt.max_depth = 10;
  EXPECT_TRUE(parse(objs, opt).root().is_object());
  opt.max_depth = 9;
  EXPECT_EQ(parse_error(objs, opt).field(), "line 1 column 46");
  // Very deep input never overflows the stack.
  const std::string huge(1000000, '[');
  EXPECT_EQ(parse_error(huge).code(), ExitCode::kDataErr);
}

TEST(JsonTest, LargeArraysSpanArenaBlocks) {
  std::string text = "[";
  for (int i = 0; i < 100000; ++i) {
    if (i) text += ',';
    text += std::to_string(i);
  }
  text += ", [[1,2],[3,4]]]";
  Document d = parse(text);
  ASSERT_EQ(d.root().size(), 100001u);
  EXPECT_EQ(d.root().at(99999).as_int64(), 99999);
  EXPECT_EQ(d.root().at(100000).at(1).at(0).as_int64(), 3);
}

TEST(JsonTest, ReparseReusesDocumentAndReleaseText) {
  Document d;
  EXPECT_FALSE(d.root().valid());
  d.reparse(R"({"a": [1, 2, 3]})", "one.json");
  EXPECT_EQ(d.root().find("a").at(2).as_int64(), 3);
  EXPECT_EQ(d.source(), "one.json");
  d.reparse(R"({"b": "x"})", "two.json");
  EXPECT_FALSE(d.root().find("a").valid());
  EXPECT_EQ(d.root().find("b").as_string(), "x");
  std::string t = d.release_text();
  EXPECT_EQ(t, R"({"b": "x"})");
  EXPECT_FALSE(d.root().valid());
  // After an error the document is empty but reusable.
  EXPECT_THROW(d.reparse("[1,", "bad.json"), Error);
  EXPECT_FALSE(d.root().valid());
  d.reparse("[7]", "three.json");
  EXPECT_EQ(d.root().at(0).as_int64(), 7);
  // Moving keeps handles valid (the arena does not move).
  Value v = d.root().at(0);
  Document moved = std::move(d);
  EXPECT_EQ(v.as_int64(), 7);
  EXPECT_EQ(moved.root().at(0).as_int64(), 7);
}

TEST(JsonTest, TypeNames) {
  EXPECT_STREQ(type_name(Type::kNull), "null");
  EXPECT_STREQ(type_name(Type::kObject), "object");
  EXPECT_STREQ(type_name(Type::kNumber), "number");
  EXPECT_EQ(Value().type(), Type::kNull);
  EXPECT_FALSE(Value().valid());
  EXPECT_EQ(Value().size(), 0u);
}

TEST(JsonTest, ParsesTheRealAnnoFrame) {
  Document d = Document::parse(read_file(test::real_frame_json()), "00093.json");
  Value r = d.root();
  EXPECT_EQ(r.size(), 24u);
  EXPECT_EQ(r.find("x").as_double(), 95.64489316993561);
  EXPECT_EQ(r.find("bounding_boxes").size(), 22u);
  EXPECT_TRUE(std::isnan(r.find("bounding_boxes").at(10).find("brake").as_double()));
  EXPECT_EQ(r.find("sensors").size(), 13u);
  // Agrees with Python on every number: sum and count of all numbers.
  const auto py = test::run_python(
      "import json,sys,math\n"
      "def walk(v):\n"
      "  if isinstance(v,bool): return (0,0.0)\n"
      "  if isinstance(v,(int,float)):\n"
      "    return (1, 0.0 if math.isnan(v) else float(v))\n"
      "  if isinstance(v,list): it=v\n"
      "  elif isinstance(v,dict): it=v.values()\n"
      "  else: return (0,0.0)\n"
      "  n=0; s=0.0\n"
      "  for x in it:\n"
      "    a,b=walk(x); n+=a; s+=b\n"
      "  return (n,s)\n"
      "n,s=walk(json.load(open(sys.argv[1])))\n"
      "print(n, repr(s))\n",
      "'" + test::real_frame_json().string() + "'");
  ASSERT_EQ(py.exit_code, 0) << py.err;
  // Same summation tree as the Python walk, so the rounding is identical.
  std::size_t count = 0;
  auto walk = [&](auto&& self, Value v) -> double {
    if (v.is_number()) {
      ++count;
      return std::isnan(v.as_double()) ? 0.0 : v.as_double();
    }
    double s = 0.0;
    if (v.is_array()) {
      for (std::size_t i = 0; i < v.size(); ++i) s += self(self, v.at(i));
    } else if (v.is_object()) {
      for (std::size_t i = 0; i < v.size(); ++i) s += self(self, v.value_at(i));
    }
    return s;
  };
  const double sum = walk(walk, r);
  const auto space = py.out.find(' ');
  EXPECT_EQ(std::to_string(count), py.out.substr(0, space));
  EXPECT_EQ(sum, std::stod(py.out.substr(space + 1)));
}

}  // namespace
}  // namespace dmoe::json
