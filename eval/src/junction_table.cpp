#include "dmoe/eval/junction_table.h"

#include <fmt/format.h>
#include <charconv>
#include <cmath>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"

namespace dmoe::eval {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_commas(std::string_view line) {
  std::vector<std::string_view> out;
  for (;;) {
    const std::size_t c = line.find(',');
    out.push_back(trim(line.substr(0, c)));
    if (c == std::string_view::npos) break;
    line.remove_prefix(c + 1);
  }
  return out;
}

}  // namespace

JunctionTable JunctionTable::load(const std::filesystem::path& path) {
  return parse(read_file(path, std::uint64_t{64} << 20), path.string());
}

JunctionTable JunctionTable::parse(std::string_view text, std::string source) {
  JunctionTable t;
  t.source_ = std::move(source);
  int col_id = -1, col_count = -1, col_len = -1, col_jc = -1;
  std::size_t ncols = 0;
  bool have_header = false;
  int line_no = 0;
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    const std::string_view raw = text.substr(0, nl);
    text.remove_prefix(nl == std::string_view::npos ? text.size() : nl + 1);
    ++line_no;
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') continue;
    const std::string field = fmt::format("line {}", line_no);
    const auto cells = split_commas(line);
    if (!have_header) {
      for (std::size_t i = 0; i < cells.size(); ++i) {
        const int ci = static_cast<int>(i);
        if (cells[i] == "route_id")
          col_id = ci;
        else if (cells[i] == "first_junction_index")
          col_count = ci;
        else if (cells[i] == "dense_route_length")
          col_len = ci;
        else if (cells[i] == "junction_completion")
          col_jc = ci;
        else
          throw_data_error(t.source_, field + " column " + std::to_string(i + 1),
                           fmt::format("unknown column '{}' (expected route_id, first_junction_index, "
                                       "dense_route_length, junction_completion)",
                                       cells[i]));
      }
      if (col_id < 0) throw_data_error(t.source_, field, "header has no route_id column");
      if ((col_count < 0) != (col_len < 0))
        throw_data_error(t.source_, field, "first_junction_index and dense_route_length go together");
      if (col_count < 0 && col_jc < 0)
        throw_data_error(t.source_, field,
                         "header needs first_junction_index,dense_route_length or junction_completion");
      ncols = cells.size();
      have_header = true;
      continue;
    }
    if (cells.size() != ncols)
      throw_data_error(t.source_, field, fmt::format("{} cells, the header has {}", cells.size(), ncols));
    JunctionEntry e;
    e.line = line_no;
    e.route_id = std::string(cells[static_cast<std::size_t>(col_id)]);
    if (e.route_id.empty()) throw_data_error(t.source_, field, "empty route_id");
    auto integer = [&](int col, const char* name) {
      const std::string_view c = cells[static_cast<std::size_t>(col)];
      long long v = 0;
      const auto r = std::from_chars(c.data(), c.data() + c.size(), v);
      if (r.ec != std::errc() || r.ptr != c.data() + c.size())
        throw_data_error(t.source_, field + " " + name, fmt::format("'{}' is not an integer", c));
      return v;
    };
    if (col_count >= 0) {
      const long long count = integer(col_count, "first_junction_index");
      const long long len = integer(col_len, "dense_route_length");
      if (len < 1 || count < 1 || count > len)
        throw_data_error(
            t.source_, field,
            fmt::format("first_junction_index {} must be in 1..dense_route_length ({})", count, len));
      e.first_junction_index = count;
      e.dense_route_length = len;
      // float(count + 8) / float(len(waypoint_route))  (§6.3)
      e.junction_completion = static_cast<double>(count + 8) / static_cast<double>(len);
    }
    if (col_jc >= 0) {
      const std::string_view c = cells[static_cast<std::size_t>(col_jc)];
      double v = 0;
      const auto r = std::from_chars(c.data(), c.data() + c.size(), v);
      if (r.ec != std::errc() || r.ptr != c.data() + c.size() || !std::isfinite(v) || v < 0)
        throw_data_error(t.source_, field + " junction_completion",
                         fmt::format("'{}' is not a finite number >= 0", c));
      if (e.first_junction_index && std::fabs(v - e.junction_completion) > 1e-9)
        throw_data_error(t.source_, field + " junction_completion",
                         fmt::format("{} but (first_junction_index + 8) / dense_route_length = {}", c,
                                     e.junction_completion));
      if (!e.first_junction_index) e.junction_completion = v;
    }
    if (t.by_id_.count(e.route_id))
      throw_data_error(
          t.source_, field,
          fmt::format("route {} already on line {}", e.route_id, t.entries_[t.by_id_[e.route_id]].line));
    t.by_id_.emplace(e.route_id, t.entries_.size());
    t.entries_.push_back(std::move(e));
  }
  if (!have_header) throw_data_error(t.source_, "", "empty junction table (no header line)");
  return t;
}

const JunctionEntry* JunctionTable::find(std::string_view route_id) const {
  const auto it = by_id_.find(route_id);
  return it == by_id_.end() ? nullptr : &entries_[it->second];
}

}  // namespace dmoe::eval
