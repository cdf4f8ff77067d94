// Text exactly as Python's `json.dump(obj, f, indent=4)` writes it, so that the
// official output files (merged.json, <stem>_ability.json; bench2drive-format.md
// §6.2, §6.3) can be reproduced byte for byte:
//  - floats as repr(): shortest round-trip digits, fixed notation when the
//    decimal exponent is in (-4, 16], else "1e-05" / "1.5e+16"; integral floats
//    keep ".0"; NaN / Infinity / -Infinity literals (allow_nan=True);
//  - strings with ensure_ascii=True: \" \\ \b \f \n \r \t, every other char
//    outside ' '..'~' as \uXXXX (lowercase hex, surrogate pairs above U+FFFF);
//  - indent=4, item separator ",\n", key separator ": ", empty containers as
//    "[]" / "{}", no trailing newline.
#pragma once

#include <string>
#include <string_view>

#include "dmoe/core/json.h"

namespace dmoe {

void append_py_float(std::string& out, double d);
void append_py_string(std::string& out, std::string_view utf8);
// Newline plus 4*level spaces.
void append_py_newline(std::string& out, int level);

// Writes a parsed JSON value at nesting `level` (the caller has written the
// indentation of the first line). Integers written without fraction/exponent
// stay integers; every other number is written as a Python float. Members
// named `skip_key` of this object (not of nested ones) are left out, as a
// record whose "index" was popped (§6.2).
void append_py_value(std::string& out, json::Value v, int level, std::string_view skip_key = {});

}  // namespace dmoe
