#include "dmoe/eval_model/classification.h"

#include "dmoe/core/error.h"

namespace dmoe::eval_model {

namespace {
double ratio(std::int64_t a, std::int64_t b) {
  return b > 0 ? static_cast<double>(a) / static_cast<double>(b) : 0.0;
}
}  // namespace

ClassificationReport classification_report(std::span<const int> truth, std::span<const int> pred,
                                           const std::vector<std::string>& classes) {
  if (truth.size() != pred.size())
    throw Error(ExitCode::kDataErr, "classification", "rows",
                std::to_string(truth.size()) + " labels for " + std::to_string(pred.size()) + " predictions");
  const std::size_t n = classes.size();
  ClassificationReport r;
  r.classes = classes;
  r.confusion.assign(n, std::vector<std::int64_t>(n, 0));
  r.per_class.assign(n, {});
  std::int64_t correct = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] < 0) continue;
    if (static_cast<std::size_t>(truth[i]) >= n || pred[i] < 0 || static_cast<std::size_t>(pred[i]) >= n)
      throw Error(ExitCode::kDataErr, "classification", "id",
                  "class id " + std::to_string(truth[i]) + " / " + std::to_string(pred[i]) + " outside 0.." +
                      std::to_string(static_cast<long>(n) - 1));
    ++r.confusion[static_cast<std::size_t>(truth[i])][static_cast<std::size_t>(pred[i])];
    ++r.samples;
    correct += truth[i] == pred[i];
  }
  r.accuracy = ratio(correct, r.samples);
  std::size_t present = 0;
  for (std::size_t c = 0; c < n; ++c) {
    ClassScores& s = r.per_class[c];
    for (std::size_t j = 0; j < n; ++j) {
      s.support += r.confusion[c][j];
      s.predicted += r.confusion[j][c];
    }
    const std::int64_t tp = r.confusion[c][c];
    s.precision = ratio(tp, s.predicted);
    s.recall = ratio(tp, s.support);
    s.f1 = s.precision + s.recall > 0 ? 2 * s.precision * s.recall / (s.precision + s.recall) : 0.0;
    if (s.support == 0 && s.predicted == 0) continue;
    ++present;
    r.macro_precision += s.precision;
    r.macro_recall += s.recall;
    r.macro_f1 += s.f1;
    const double w = static_cast<double>(s.support);
    r.weighted_precision += w * s.precision;
    r.weighted_recall += w * s.recall;
    r.weighted_f1 += w * s.f1;
  }
  if (present > 0) {
    r.macro_precision /= static_cast<double>(present);
    r.macro_recall /= static_cast<double>(present);
    r.macro_f1 /= static_cast<double>(present);
  }
  if (r.samples > 0) {
    const auto total = static_cast<double>(r.samples);
    r.weighted_precision /= total;
    r.weighted_recall /= total;
    r.weighted_f1 /= total;
  }
  return r;
}

Json to_json(const ClassificationReport& r) {
  Json per = Json::object();
  for (std::size_t c = 0; c < r.classes.size(); ++c) {
    const ClassScores& s = r.per_class[c];
    per[r.classes[c]] = {{"precision", s.precision},
                         {"recall", s.recall},
                         {"f1", s.f1},
                         {"support", s.support},
                         {"predicted", s.predicted}};
  }
  return {{"samples", r.samples},
          {"accuracy", r.samples > 0 ? Json(r.accuracy) : Json(nullptr)},
          {"macro_avg", {{"precision", r.macro_precision}, {"recall", r.macro_recall}, {"f1", r.macro_f1}}},
          {"weighted_avg",
           {{"precision", r.weighted_precision}, {"recall", r.weighted_recall}, {"f1", r.weighted_f1}}},
          {"classes", r.classes},
          {"per_class", per},
          {"confusion", r.confusion}};
}

}  // namespace dmoe::eval_model
