#include "pickle_repr.h"

#include <algorithm>
#include <cstdint>
#include <string_view>
#include <vector>

#include "dmoe/core/py_float.h"
#include "dmoe/core/utf8.h"

namespace dmoe::test {
namespace {

using dataset::PickleDoc;
using dataset::PyType;
using dataset::PyValue;

void append_hex(std::string& out, std::uint32_t v, int width) {
  static const char* hex = "0123456789abcdef";
  for (int i = width - 1; i >= 0; --i) out += hex[(v >> (4 * i)) & 15];
}

// The quote Python picks: ' unless the text has ' and no ".
char quote_for(std::string_view s) {
  const bool has_sq = s.find('\'') != std::string_view::npos;
  const bool has_dq = s.find('"') != std::string_view::npos;
  return (has_sq && !has_dq) ? '"' : '\'';
}

// One byte of a str (ASCII) or bytes literal quoted with q.
void append_ascii(std::string& out, unsigned char c, char q) {
  if (c == static_cast<unsigned char>(q) || c == '\\') {
    out += '\\';
    out += static_cast<char>(c);
  } else if (c == '\t') {
    out += "\\t";
  } else if (c == '\n') {
    out += "\\n";
  } else if (c == '\r') {
    out += "\\r";
  } else if (c < 0x20 || c >= 0x7f) {
    out += "\\x";
    append_hex(out, c, 2);
  } else {
    out += static_cast<char>(c);
  }
}

std::string str_repr(std::string_view s) {
  const char q = quote_for(s);
  std::string out(1, q);
  for (std::size_t i = 0; i < s.size();) {
    if (static_cast<unsigned char>(s[i]) < 0x80) {
      append_ascii(out, static_cast<unsigned char>(s[i]), q);
      ++i;
      continue;
    }
    const std::size_t start = i;
    const char32_t cp = utf8_next(s, i);
    // Not printable for Python: C1 controls, NBSP, soft hyphen, line/paragraph separators.
    if (cp <= 0xA0 || cp == 0xAD || cp == 0x2028 || cp == 0x2029) {
      out += cp <= 0xFF ? "\\x" : "\\u";
      append_hex(out, cp, cp <= 0xFF ? 2 : 4);
    } else {
      out.append(s.substr(start, i - start));
    }
  }
  out += q;
  return out;
}

std::string bytes_repr(std::string_view s) {
  const char q = quote_for(s);
  std::string out = "b";
  out += q;
  for (unsigned char c : s) append_ascii(out, c, q);
  out += q;
  return out;
}

class Repr {
 public:
  Repr(const PickleDoc& doc, std::size_t max_depth) : doc_(doc), max_depth_(max_depth) {}

  void value(PyValue v, std::size_t depth) {
    if (depth > max_depth_) {
      out += "...";
      return;
    }
    switch (v.type()) {
      case PyType::kNone:
        out += "None";
        return;
      case PyType::kBool:
        out += doc_.as_bool(v) ? "True" : "False";
        return;
      case PyType::kInt:
        out += std::to_string(doc_.as_int(v));
        return;
      case PyType::kFloat:
        append_py_float_repr(out, doc_.as_number(v));
        return;
      case PyType::kStr:
        out += str_repr(doc_.as_str(v));
        return;
      case PyType::kBytes:
        out += bytes_repr(doc_.as_bytes(v));
        return;
      case PyType::kGlobal:
        out += std::string("<global ") + dataset::py_global_name(doc_.as_global(v)) + ">";
        return;
      case PyType::kDtype:
        out += "dtype(" + str_repr(doc_.dtype_descr(v)) + ")";
        return;
      case PyType::kTuple: {
        const std::size_t n = doc_.size(v);
        out += '(';
        for (std::size_t i = 0; i < n; ++i) {
          if (i) out += ", ";
          value(doc_.at(v, i), depth + 1);
        }
        if (n == 1) out += ',';
        out += ')';
        return;
      }
      case PyType::kList:
      case PyType::kDict: {
        const bool is_list = v.type() == PyType::kList;
        const std::uint64_t id = doc_.identity(v);
        if (std::find(active_.begin(), active_.end(), id) != active_.end()) {
          out += is_list ? "[...]" : "{...}";
          return;
        }
        active_.push_back(id);
        const std::size_t n = doc_.size(v);
        out += is_list ? '[' : '{';
        for (std::size_t i = 0; i < n; ++i) {
          if (i) out += ", ";
          if (is_list) {
            value(doc_.at(v, i), depth + 1);
          } else {
            value(doc_.key_at(v, i), depth + 1);
            out += ": ";
            value(doc_.value_at(v, i), depth + 1);
          }
        }
        out += is_list ? ']' : '}';
        active_.pop_back();
        return;
      }
      case PyType::kNdArray: {
        const dataset::NdArrayView a = doc_.ndarray(v);
        out += "array(shape=(";
        for (std::size_t i = 0; i < a.shape.size(); ++i) {
          if (i) out += ", ";
          out += std::to_string(a.shape[i]);
        }
        if (a.shape.size() == 1) out += ',';
        out += "), dtype=";
        out += a.dtype.empty() ? "None" : str_repr(a.dtype);
        out += ", data=";
        value(a.data, depth + 1);
        out += ')';
        return;
      }
    }
  }

  std::string out;

 private:
  const PickleDoc& doc_;
  std::size_t max_depth_;
  std::vector<std::uint64_t> active_;
};

}  // namespace

std::string py_repr(const PickleDoc& doc, PyValue v, std::size_t max_depth) {
  Repr r(doc, max_depth);
  r.value(v, 0);
  return std::move(r.out);
}

}  // namespace dmoe::test
