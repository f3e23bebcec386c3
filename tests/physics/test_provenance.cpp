// Provenance: the build description names every field, and two builds differ exactly in the
// fields that differ (the session refuses a checkpoint of another build by this comparison).
#include <gtest/gtest.h>

#include <string>

#include "sphero/core/provenance.hpp"

namespace sphero {
namespace {

TEST(Provenance, ThisBuildIsDescribedAndEqualToItself) {
  const Provenance p = provenance();
  for (const std::string* f :
       {&p.code_version, &p.version, &p.compiler, &p.build_type, &p.build_flags, &p.isa})
    EXPECT_FALSE(f->empty());
  const std::string d = describe_build(p);
  for (const std::string* f : {&p.code_version, &p.compiler, &p.build_flags, &p.isa})
    EXPECT_NE(d.find(*f), std::string::npos) << d;
  EXPECT_EQ(build_difference(p, p), "");
}

TEST(Provenance, EveryFieldCountsAndIsNamedWithBothValues) {
  const Provenance a{"v1", "0.1.0", "GNU 12", "Release", "-O3", "x86-64 avx2"};
  const std::pair<std::string Provenance::*, const char*> fields[] = {
      {&Provenance::code_version, "code_version"}, {&Provenance::version, "version"},
      {&Provenance::compiler, "compiler"},         {&Provenance::build_type, "build_type"},
      {&Provenance::build_flags, "build_flags"},   {&Provenance::isa, "isa"}};
  for (const auto& [member, name] : fields) {
    Provenance b = a;
    b.*member += "-other";
    const std::string d = build_difference(a, b);
    EXPECT_EQ(d, std::string(name) + " '" + a.*member + "' vs '" + b.*member + "'");
  }
  Provenance c = a;
  c.isa = "x86-64";
  c.compiler = "GNU 13";
  EXPECT_EQ(build_difference(a, c), "compiler 'GNU 12' vs 'GNU 13'; isa 'x86-64 avx2' vs 'x86-64'");
}

}  // namespace
}  // namespace sphero
