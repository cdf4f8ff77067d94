#include <gtest/gtest.h>

#include <string>

#include "dmoe/audit/audit.h"
#include "dmoe/audit/cli.h"
#include "options_support.h"

namespace dmoe::audit {
namespace {

AuditOptions good() {
  AuditOptions o;
  o.labels = "labels";
  o.data_root = "data";
  o.out = "report";
  return o;
}

template <class Edit>
void expect_refused(Edit edit, const std::string& option) {
  test::expect_refused(good(), edit, option);
}

TEST(AuditOptionsValidate, RefusesBadValuesNamingThem) {
  expect_refused([](AuditOptions& o) { o.labels.clear(); }, "LABELS");
  expect_refused([](AuditOptions& o) { o.data_root.clear(); }, "--data");
  expect_refused([](AuditOptions& o) { o.out.clear(); }, "--out");
  expect_refused([](AuditOptions& o) { o.workers = -2; }, "--workers");
}

TEST(AuditOptionsValidate, RunAuditCallsIt) {
  AuditOptions o;
  o.labels = "labels";
  o.out = "report";
  test::expect_usage_error([&] { (void)run_audit(o); }, "--data");
}

TEST(AuditCli, DefaultsAreAuditOptions) {
  const AuditOptions o;
  EXPECT_EQ(std::stoull(test::cli_default(register_cli, {"audit"}, "--seed")), o.seed);
  EXPECT_EQ(std::stoi(test::cli_default(register_cli, {"audit"}, "--workers")), o.workers);
}

}  // namespace
}  // namespace dmoe::audit
