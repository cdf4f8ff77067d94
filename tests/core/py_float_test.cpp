// repr(float) against Debian's python3, and the JSON spelling of non-finite values.
#include "dmoe/core/py_float.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "dmoe/core/py_json.h"
#include "test_support.h"

namespace dmoe {
namespace {

TEST(PyFloat, ReprEqualsPython) {
  const std::vector<double> values = {5.0,
                                      -1.0,
                                      0.0,
                                      -0.0,
                                      0.1,
                                      1e-5,
                                      1.5e-5,
                                      0.0001,
                                      1e16,
                                      1e15,
                                      123.456,
                                      1e22,
                                      2.5e-300,
                                      1234567.125,
                                      100.0,
                                      -90.0,
                                      static_cast<double>(0.1f),
                                      9999999999999998.0,
                                      0.000123,
                                      5e-324,
                                      1.7976931348623157e308,
                                      -123456789012345678.0};
  std::string args, ours;
  for (double v : values) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    args += std::string(" ") + buf;
    ours += py_float_repr(v) + "\n";
  }
  const auto py = test::run_python("import sys\nfor a in sys.argv[1:]: print(repr(float(a)))\n", args);
  ASSERT_EQ(py.exit_code, 0) << py.err;
  EXPECT_EQ(ours, py.out);
  EXPECT_EQ(py_float_repr(5.0), "5.0");
  EXPECT_EQ(py_float_repr(1e-5), "1e-05");
  EXPECT_EQ(py_float_repr(1e16), "1e+16");
  EXPECT_EQ(py_float_repr(0.0001), "0.0001");
}

TEST(PyFloat, NonFiniteReprAndJson) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(py_float_repr(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(py_float_repr(inf), "inf");
  EXPECT_EQ(py_float_repr(-inf), "-inf");
  std::string j;
  append_py_float(j, -inf);
  j += ' ';
  append_py_float(j, std::numeric_limits<double>::quiet_NaN());
  j += ' ';
  append_py_float(j, 2.5);
  EXPECT_EQ(j, "-Infinity NaN 2.5");
  std::string r = "x=";
  append_py_float_repr(r, 1e300);
  EXPECT_EQ(r, "x=1e+300");
}

}  // namespace
}  // namespace dmoe
