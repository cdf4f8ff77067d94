#include "dmoe/core/yaml_reader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <vector>

#include "dmoe/core/error.h"

namespace dmoe::yaml {

void fail(const std::string& source, const std::string& key, const std::string& message) {
  throw Error(ExitCode::kConfig, source, key, message);
}

std::string join(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

std::string where(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  if (m.line < 0) return "";
  return " (line " + std::to_string(m.line + 1) + ")";
}

YAML::Node load(std::string_view text, const std::string& source) {
  try {
    return YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    fail(source, "line " + std::to_string(e.mark.line + 1) + " column " + std::to_string(e.mark.column + 1),
         "not valid YAML: " + e.msg);
  }
}

void set_path(YAML::Node& root, std::string_view path, std::string_view value, const std::string& source) {
  const std::string full(path);
  std::vector<std::string> segs;
  for (std::size_t b = 0;;) {
    const std::size_t e = path.find('.', b);
    segs.emplace_back(path.substr(b, e == std::string_view::npos ? std::string_view::npos : e - b));
    if (segs.back().empty()) fail(source, full, "empty key in the dotted path");
    if (e == std::string_view::npos) break;
    b = e + 1;
  }
  const YAML::Node parsed = load(value, source + " " + full);
  // yaml-cpp nodes are handles: `cur = x` would overwrite the node cur refers to,
  // so walk with reset() (rebinding the handle).
  YAML::Node cur;
  cur.reset(root);
  if (!cur.IsDefined() || cur.IsNull()) cur = YAML::Node(YAML::NodeType::Map);
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const std::string& k = segs[i];
    const bool last = i + 1 == segs.size();
    if (cur.IsSequence()) {
      YAML::Node elem(YAML::NodeType::Undefined);
      for (std::size_t j = 0; j < cur.size(); ++j) {
        const YAML::Node e = cur[j];
        if ((e.IsMap() && e["name"] && e["name"].IsScalar() && e["name"].Scalar() == k) ||
            std::to_string(j) == k) {
          elem.reset(cur[j]);
          break;
        }
      }
      if (!elem.IsDefined()) fail(source, full, "no element named or numbered '" + k + "' in the list");
      if (last) fail(source, full, "cannot replace a whole list element; set one of its keys");
      cur.reset(elem);
      continue;
    }
    if (!cur.IsMap()) fail(source, full, "'" + k + "' is below a single value");
    if (last) {
      cur[k] = parsed;
      break;
    }
    YAML::Node next = cur[k];
    if (!next.IsDefined() || next.IsNull()) {
      cur[k] = YAML::Node(YAML::NodeType::Map);
      next = cur[k];
    }
    cur.reset(next);
  }
}

void apply_assignment(YAML::Node& root, std::string_view assignment, const std::string& source) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0)
    fail(source, std::string(assignment), "expected key=value (a dotted key path, e.g. a.b=1)");
  set_path(root, assignment.substr(0, eq), assignment.substr(eq + 1), source);
}

void Reader::expect_map(const YAML::Node& n, const std::string& path,
                        std::initializer_list<std::string_view> allowed) {
  if (!n.IsMap()) fail(source_, path.empty() ? "<root>" : path, "expected a mapping" + where(n));
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
      std::string list;
      for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      fail(source_, join(path, k), "unknown key" + where(kv.first) + "; expected one of: " + list);
    }
  }
}

YAML::Node Reader::map(const YAML::Node& parent, const std::string& path, std::string_view key,
                       std::initializer_list<std::string_view> allowed) {
  YAML::Node n = child(parent, path, key);
  if (!n) return n;
  expect_map(n, join(path, key), allowed);
  return n;
}

YAML::Node Reader::child(const YAML::Node& parent, const std::string& path, std::string_view key) {
  if (!parent || !parent.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node n = parent[std::string(key)];
  if (n && n.IsNull()) fail(source_, join(path, key), "has no value" + where(n));
  return n;
}

std::string Reader::scalar(const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) fail(source_, key, "expected a single value" + where(n));
  return n.Scalar();
}

namespace {

// A whole scalar as T by std::from_chars (a leading '+' allowed).
template <class T>
bool parse_all(const std::string& s, T& v) {
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (b != e && *b == '+') ++b;
  const auto [p, ec] = std::from_chars(b, e, v);
  return ec == std::errc() && p == e;
}

}  // namespace

double Reader::number(const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) fail(source_, key, "expected a number" + where(n));
  double v = 0;
  if (!parse_all(n.Scalar(), v) || !std::isfinite(v))
    fail(source_, key, "expected a finite number, got '" + n.Scalar() + "'" + where(n));
  return v;
}

int Reader::integer(const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) fail(source_, key, "expected an integer" + where(n));
  int v = 0;
  if (!parse_all(n.Scalar(), v))
    fail(source_, key, "expected an integer, got '" + n.Scalar() + "'" + where(n));
  return v;
}

bool Reader::boolean(const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) fail(source_, key, "expected true or false" + where(n));
  const std::string& s = n.Scalar();
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  fail(source_, key, "expected true or false, got '" + s + "'" + where(n));
}

std::vector<std::string> Reader::list(const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence()) fail(source_, key, "expected a list" + where(n));
  std::vector<std::string> v;
  std::size_t i = 0;
  for (const auto& e : n) v.push_back(scalar(e, key + "[" + std::to_string(i++) + "]"));
  return v;
}

void Reader::get(const YAML::Node& parent, const std::string& path, std::string_view key, double& out) {
  if (const YAML::Node n = child(parent, path, key)) out = number(n, join(path, key));
}

void Reader::get(const YAML::Node& parent, const std::string& path, std::string_view key, int& out) {
  if (const YAML::Node n = child(parent, path, key)) out = integer(n, join(path, key));
}

void Reader::get(const YAML::Node& parent, const std::string& path, std::string_view key, bool& out) {
  if (const YAML::Node n = child(parent, path, key)) out = boolean(n, join(path, key));
}

void Reader::get(const YAML::Node& parent, const std::string& path, std::string_view key, std::string& out) {
  if (const YAML::Node n = child(parent, path, key)) out = scalar(n, join(path, key));
}

void Reader::get(const YAML::Node& parent, const std::string& path, std::string_view key,
                 std::vector<std::string>& out) {
  if (const YAML::Node n = child(parent, path, key)) out = list(n, join(path, key));
}

void Reader::get(const YAML::Node& parent, const std::string& path, std::string_view key,
                 std::optional<double>& out) {
  if (!parent || !parent.IsMap()) return;
  const YAML::Node n = parent[std::string(key)];
  if (!n) return;
  if (n.IsNull()) {
    out.reset();
    return;
  }
  out = number(n, join(path, key));
}

}  // namespace dmoe::yaml
