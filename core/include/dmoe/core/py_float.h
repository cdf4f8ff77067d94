// A float exactly as CPython's repr() and str() write it (float_repr_style
// 'short'): the shortest digits that read back to the same double (dtoa mode
// 0; libstdc++'s Ryu here), in fixed notation when the decimal point position
// is in (-4, 16] and in exponent form otherwise ("1e-05", "1.5e+16", at least
// two exponent digits); integral values keep ".0"; "-0.0", "nan", "inf",
// "-inf". json.dumps writes the same digits (py_json.h spells the non-finite
// values as JSON's NaN / Infinity).
#pragma once

#include <string>

namespace dmoe {

void append_py_float_repr(std::string& out, double d);
std::string py_float_repr(double d);

}  // namespace dmoe
