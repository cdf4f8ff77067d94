// A router's classification report, as sklearn's classification_report and
// confusion_matrix give it (drivemoe-implementation.md §6.1 "Router accuracy"):
// accuracy, per-class precision / recall / F1 / support, macro and weighted
// averages, and the confusion matrix (rows: ground truth, columns: predicted).
// Conventions (sklearn's): a precision or recall with a zero denominator is 0
// (zero_division = 0); the macro and weighted averages run over the classes that
// occur in the ground truth or the predictions. Torch-free.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "dmoe/core/ordered_json.h"

namespace dmoe::eval_model {

struct ClassScores {
  double precision = 0, recall = 0, f1 = 0;
  std::int64_t support = 0;    // ground-truth rows of the class
  std::int64_t predicted = 0;  // rows predicted as the class
};

struct ClassificationReport {
  std::vector<std::string> classes;
  std::vector<std::vector<std::int64_t>> confusion;  // [truth][pred]
  std::vector<ClassScores> per_class;
  std::int64_t samples = 0;
  double accuracy = 0;
  double macro_precision = 0, macro_recall = 0, macro_f1 = 0;
  double weighted_precision = 0, weighted_recall = 0, weighted_f1 = 0;
};

// Rows with truth < 0 (no label) are skipped; ids must be < classes.size()
// (else Error(kDataErr, "classification", "id")).
ClassificationReport classification_report(std::span<const int> truth, std::span<const int> pred,
                                           const std::vector<std::string>& classes);

Json to_json(const ClassificationReport& r);

}  // namespace dmoe::eval_model
