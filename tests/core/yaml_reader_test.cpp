#include "dmoe/core/yaml_reader.h"

#include <gtest/gtest.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "dmoe/core/error.h"

namespace dmoe::yaml {
namespace {

// Expects Error(kConfig, "t.yaml", key) whose message contains `what`.
void expect_error(const std::function<void()>& f, const std::string& key, const std::string& what) {
  try {
    f();
    ADD_FAILURE() << "no error for " << key;
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_EQ(e.file(), "t.yaml");
    EXPECT_EQ(e.field(), key) << e.what();
    EXPECT_NE(e.message().find(what), std::string::npos) << e.what();
  }
}

TEST(YamlReader, TypedGettersKeepDefaultsWhenAbsent) {
  const YAML::Node root = load(
      "a:\n  x: 2.5\n  n: +3\n  b: True\n  s: hello\n  l: [p, q]\n  none: null\n  some: 0.25\n", "t.yaml");
  Reader r("t.yaml");
  r.expect_map(root, "", {"a"});
  const YAML::Node a = r.map(root, "", "a", {"x", "n", "b", "s", "l", "none", "some"});
  ASSERT_TRUE(a);
  double x = 0, missing = 7;
  int n = 0;
  bool b = false;
  std::string s;
  std::vector<std::string> l;
  std::optional<double> none = 1.0, some, absent = 4.0;
  r.get(a, "a", "x", x);
  r.get(a, "a", "missing", missing);
  r.get(a, "a", "n", n);
  r.get(a, "a", "b", b);
  r.get(a, "a", "s", s);
  r.get(a, "a", "l", l);
  r.get(a, "a", "none", none);
  r.get(a, "a", "some", some);
  r.get(a, "a", "absent", absent);
  EXPECT_EQ(x, 2.5);
  EXPECT_EQ(missing, 7);
  EXPECT_EQ(n, 3);
  EXPECT_TRUE(b);
  EXPECT_EQ(s, "hello");
  EXPECT_EQ(l, (std::vector<std::string>{"p", "q"}));
  EXPECT_FALSE(none.has_value());
  EXPECT_EQ(some, 0.25);
  EXPECT_EQ(absent, 4.0);
  EXPECT_FALSE(r.map(root, "", "nothing", {}));  // an absent mapping
  EXPECT_TRUE(load("", "t.yaml").IsNull());
}

TEST(YamlReader, ErrorsNameTheFileTheKeyPathAndTheLine) {
  Reader r("t.yaml");
  const YAML::Node root =
      load("top:\n  typo: 1\n  num: wide\n  int: 1.5\n  flag: yes\n  empty:\n  lst: [[1]]\n", "t.yaml");
  expect_error(
      [&] {
        r.map(root, "", "top", {"num", "int"});
      },
      "top.typo", "unknown key (line 2); expected one of: num, int");
  const YAML::Node t = root["top"];
  double d = 0;
  int i = 0;
  bool b = false;
  std::vector<std::string> v;
  expect_error([&] { r.get(t, "top", "num", d); }, "top.num",
               "expected a finite number, got 'wide' (line 3)");
  expect_error([&] { r.get(t, "top", "int", i); }, "top.int", "expected an integer, got '1.5'");
  expect_error([&] { r.get(t, "top", "flag", b); }, "top.flag", "expected true or false, got 'yes'");
  expect_error([&] { r.get(t, "top", "empty", d); }, "top.empty", "has no value");
  expect_error([&] { r.get(t, "top", "lst", v); }, "top.lst[0]", "expected a single value");
  expect_error([&] { r.get(t, "top", "num", v); }, "top.num", "expected a list");
  expect_error([&] { r.expect_map(load("[1]", "t.yaml"), "", {}); }, "<root>", "expected a mapping");
  expect_error([&] { load("a: [\n", "t.yaml"); }, "line 2 column 1", "not valid YAML");
}

}  // namespace
}  // namespace dmoe::yaml

TEST(YamlSetPath, SetsNestedKeysCreatingMapsAndAddressesListElementsByName) {
  YAML::Node root =
      dmoe::yaml::load("a: {b: 1}\nstages:\n  - {name: s1, lr: 1}\n  - {name: s2, lr: 2}\n", "t.yaml");
  dmoe::yaml::apply_assignment(root, "a.b=5", "--set");
  dmoe::yaml::apply_assignment(root, "a.c.d=x", "--set");
  dmoe::yaml::apply_assignment(root, "stages.s2.lr=0.5", "--set");
  dmoe::yaml::apply_assignment(root, "stages.0.lr=7", "--set");
  dmoe::yaml::apply_assignment(root, "list=[1, 2]", "--set");
  EXPECT_EQ(root["a"]["b"].Scalar(), "5");
  EXPECT_EQ(root["a"]["c"]["d"].Scalar(), "x");
  EXPECT_EQ(root["stages"][1]["lr"].Scalar(), "0.5");
  EXPECT_EQ(root["stages"][0]["lr"].Scalar(), "7");
  EXPECT_EQ(root["stages"][0]["name"].Scalar(), "s1");
  ASSERT_TRUE(root["list"].IsSequence());
  EXPECT_EQ(root["list"].size(), 2u);
}

TEST(YamlSetPath, RefusesMalformedAssignmentsNamingTheOption) {
  YAML::Node root = dmoe::yaml::load("a: 1\nstages: [{name: s1}]\n", "t.yaml");
  for (const char* bad : {"novalue", "=3", "a..b=1", "a.b=1", "stages.s9.lr=1", "stages.s1=2"}) {
    try {
      dmoe::yaml::apply_assignment(root, bad, "--set");
      ADD_FAILURE() << bad << " was accepted";
    } catch (const dmoe::Error& e) {
      EXPECT_EQ(e.code(), dmoe::ExitCode::kConfig) << bad;
      EXPECT_NE(std::string(e.what()).find("--set"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(root["a"].Scalar(), "1");
}
