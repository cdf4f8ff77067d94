#include "dmoe/core/py_json.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>

namespace dmoe {

void append_py_float(std::string& out, double d) {
  if (std::isnan(d)) {
    out += "NaN";
    return;
  }
  if (std::isinf(d)) {
    out += d > 0 ? "Infinity" : "-Infinity";
    return;
  }
  // Shortest round-trip digits (Ryu in libstdc++), like Python's repr (dtoa mode 0).
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, d, std::chars_format::scientific);
  std::string_view s(buf, static_cast<std::size_t>(res.ptr - buf));  // [-]d[.ddd]e(+|-)XX
  if (!s.empty() && s.front() == '-') {
    out += '-';
    s.remove_prefix(1);
  }
  const std::size_t e = s.find('e');
  std::string digits;
  for (char c : s.substr(0, e))
    if (c != '.') digits += c;
  const int exp10 = std::atoi(std::string(s.substr(e + 1)).c_str());
  const int decpt = exp10 + 1;  // value = 0.<digits> * 10^decpt
  const int nd = static_cast<int>(digits.size());
  if (decpt > -4 && decpt <= 16) {  // Python float_repr_style 'short' rule
    if (decpt <= 0) {
      out += "0.";
      out.append(static_cast<std::size_t>(-decpt), '0');
      out += digits;
    } else if (decpt >= nd) {
      out += digits;
      out.append(static_cast<std::size_t>(decpt - nd), '0');
      out += ".0";
    } else {
      out.append(digits, 0, static_cast<std::size_t>(decpt));
      out += '.';
      out.append(digits, static_cast<std::size_t>(decpt));
    }
  } else {
    out += digits[0];
    if (nd > 1) {
      out += '.';
      out.append(digits, 1);
    }
    const int x = decpt - 1;
    out += x < 0 ? "e-" : "e+";
    const int ax = std::abs(x);
    if (ax < 10) out += '0';
    out += std::to_string(ax);
  }
}

namespace {

void append_u(std::string& out, std::uint32_t cp) {
  static const char* hex = "0123456789abcdef";
  out += "\\u";
  for (int shift = 12; shift >= 0; shift -= 4) out += hex[(cp >> shift) & 0xF];
}

// Decodes one UTF-8 sequence at s[i]; advances i. Invalid bytes -> U+FFFD.
std::uint32_t next_code_point(std::string_view s, std::size_t& i) {
  const auto b0 = static_cast<unsigned char>(s[i]);
  int len = b0 >= 0xF0 ? 4 : b0 >= 0xE0 ? 3 : b0 >= 0xC0 ? 2 : 0;
  if (len == 0 || i + static_cast<std::size_t>(len) > s.size()) {
    ++i;
    return 0xFFFD;
  }
  std::uint32_t cp = b0 & (0x7F >> len);
  for (int k = 1; k < len; ++k) {
    const auto b = static_cast<unsigned char>(s[i + static_cast<std::size_t>(k)]);
    if ((b & 0xC0) != 0x80) {
      ++i;
      return 0xFFFD;
    }
    cp = (cp << 6) | (b & 0x3F);
  }
  i += static_cast<std::size_t>(len);
  return cp;
}

}  // namespace

void append_py_string(std::string& out, std::string_view s) {
  out += '"';
  for (std::size_t i = 0; i < s.size();) {
    const char c = s[i];
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x80) {
      const std::uint32_t cp = next_code_point(s, i);
      if (cp >= 0x10000) {
        const std::uint32_t v = cp - 0x10000;
        append_u(out, 0xD800 | (v >> 10));
        append_u(out, 0xDC00 | (v & 0x3FF));
      } else {
        append_u(out, cp);
      }
      continue;
    }
    ++i;
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (u < 0x20 || u == 0x7F)
          append_u(out, u);
        else
          out += c;
    }
  }
  out += '"';
}

void append_py_newline(std::string& out, int level) {
  out += '\n';
  out.append(static_cast<std::size_t>(4 * level), ' ');
}

void append_py_value(std::string& out, json::Value v, int level, std::string_view skip_key) {
  switch (v.type()) {
    case json::Type::kNull:
      out += "null";
      return;
    case json::Type::kBool:
      out += v.as_bool() ? "true" : "false";
      return;
    case json::Type::kNumber:
      if (v.is_integer())
        out += std::to_string(v.as_int64());
      else
        append_py_float(out, v.as_double());
      return;
    case json::Type::kString:
      append_py_string(out, v.as_string());
      return;
    case json::Type::kArray: {
      if (v.size() == 0) {
        out += "[]";
        return;
      }
      out += '[';
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (i) out += ',';
        append_py_newline(out, level + 1);
        append_py_value(out, v.at(i), level + 1);
      }
      append_py_newline(out, level);
      out += ']';
      return;
    }
    case json::Type::kObject: {
      bool first = true;
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (!skip_key.empty() && v.key_at(i) == skip_key) continue;
        out += first ? "{" : ",";
        first = false;
        append_py_newline(out, level + 1);
        append_py_string(out, v.key_at(i));
        out += ": ";
        append_py_value(out, v.value_at(i), level + 1);
      }
      if (first) {
        out += "{}";
        return;
      }
      append_py_newline(out, level);
      out += '}';
      return;
    }
  }
}

}  // namespace dmoe
