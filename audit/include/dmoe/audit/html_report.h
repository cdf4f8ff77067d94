// The human-readable renderings of audit.json: a self-contained index.html
// (inline CSS, inline SVG charts, pictures as data: URIs — opens offline) and
// audit.md (tables and a dataset-card stub with the HF template headings).
// Both are pure functions of the audit document and the picture bytes.
#pragma once

#include <string>
#include <vector>

#include "dmoe/core/base64.h"
#include "dmoe/core/ordered_json.h"

namespace dmoe::audit {

struct SampleImages {
  std::string id;    // as audit.json samples[].id
  std::string bev;   // PNG bytes
  std::string cams;  // JPEG bytes
};

std::string render_html(const Json& audit, const std::vector<SampleImages>& samples);
std::string render_markdown(const Json& audit);

// SVG building blocks (exposed for tests).
// Horizontal bars, one per (label, value); values >= 0.
std::string svg_bar_chart(const std::vector<std::string>& labels, const std::vector<double>& values,
                          const std::string& title, const std::string& value_suffix = "");
// A k x k heat map with counts; rows = audited labels, columns = reference.
std::string svg_confusion(const std::vector<std::string>& classes,
                          const std::vector<std::vector<double>>& matrix, const std::string& title,
                          const std::string& row_title, const std::string& col_title);

// core/base64.h, under its old name here too.
using dmoe::base64_encode;

}  // namespace dmoe::audit
