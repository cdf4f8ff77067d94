#include "dmoe/core/py_json.h"

#include <cmath>
#include <cstdint>

#include "dmoe/core/py_float.h"
#include "dmoe/core/utf8.h"

namespace dmoe {

void append_py_float(std::string& out, double d) {
  if (std::isfinite(d))
    append_py_float_repr(out, d);
  else
    out += std::isnan(d) ? "NaN" : d > 0 ? "Infinity" : "-Infinity";  // allow_nan=True
}

namespace {

void append_u(std::string& out, std::uint32_t cp) {
  static const char* hex = "0123456789abcdef";
  out += "\\u";
  for (int shift = 12; shift >= 0; shift -= 4) out += hex[(cp >> shift) & 0xF];
}

}  // namespace

void append_py_string(std::string& out, std::string_view s) {
  out += '"';
  for (std::size_t i = 0; i < s.size();) {
    const char c = s[i];
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x80) {
      const std::uint32_t cp = utf8_next(s, i);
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
