#include "dmoe/audit/audit.h"
#include "dmoe/core/option_check.h"

namespace dmoe::audit {

void AuditOptions::validate() const {
  options::require(!labels.empty(), "LABELS", "a labels folder is required");
  options::require(!data_root.empty(), "--data", "a data root is required");
  options::require(!out.empty(), "--out", "a report folder is required");
  options::at_least("--workers", workers, 0);
}

}  // namespace dmoe::audit
