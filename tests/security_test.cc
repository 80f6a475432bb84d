// dds/security.h: what the launcher reads from given DDS Security documents (no DDS, no openssl):
// a grant's allowed domains as Fast DDS 2.9 reads them, and whether a governance controls joining.
#include "dronegame/dds/security.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace dronegame::dds {
namespace {

/// `text` in a temporary file, removed with the object.
class TextFile {
 public:
  explicit TextFile(const std::string& text) {
    char name[] = "/tmp/dronegame-security-test-XXXXXX";
    const int fd = ::mkstemp(name);
    EXPECT_GE(fd, 0);
    ::close(fd);
    path_ = name;
    std::ofstream(path_) << text;
  }
  ~TextFile() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

std::string Grant(const std::string& domains) {
  return "<dds><permissions><grant name=\"g\"><subject_name>CN=planner-0</subject_name>"
         "<validity><not_before>2026-01-01T00:00:00</not_before><not_after>2027-01-01T00:00:00</not_after></validity>"
         "<allow_rule><domains>" + domains + "</domains><publish><topics><topic>*</topic></topics></publish></allow_rule>"
         "<default>DENY</default></grant></permissions></dds>";
}

// Fast DDS 2.9 keeps an id N as (N, 0) and a range as (min, max), a bound left out as 0, and
// reads (first, 0) as first alone: a range with a min only allows that domain alone (the check
// had read it as min and up, passing material whose participants the others would refuse).
TEST(PermissionsGrant, DomainsAreReadAsFastDdsReadsThem) {
  struct Case {
    std::string domains;
    long long domain;
    bool allowed;
  };
  for (const Case& c : std::vector<Case>{
           {"<id>7</id>", 7, true},
           {"<id>7</id>", 8, false},
           {"<id>3</id><id>7</id>", 7, true},
           {"<id_range><min>5</min><max>9</max></id_range>", 7, true},
           {"<id_range><min>5</min><max>9</max></id_range>", 10, false},
           {"<id_range><min>5</min></id_range>", 5, true},
           {"<id_range><min>5</min></id_range>", 7, false},
           {"<id_range><min>7</min><max>0</max></id_range>", 7, true},
           {"<id_range><max>9</max></id_range>", 0, true},
           {"<id_range><max>9</max></id_range>", 9, true},
       }) {
    const TextFile f(Grant(c.domains));
    const std::vector<PermissionsGrant> g = GrantsOf(f.path());
    ASSERT_EQ(g.size(), 1u);
    EXPECT_EQ(g[0].subject, "CN=planner-0");
    EXPECT_EQ(g[0].Allows(c.domain), c.allowed) << c.domains << ", domain " << c.domain;
  }
  // A deny rule names no allowed domain.
  const TextFile deny(
      "<dds><permissions><grant name=\"g\"><subject_name>CN=x</subject_name><deny_rule><domains><id>7</id></domains>"
      "</deny_rule><default>DENY</default></grant></permissions></dds>");
  EXPECT_FALSE(GrantsOf(deny.path()).at(0).Allows(7));
}

// Only a governance that controls joining makes a remote participant's grant name the domain
// (check_remote_participant returns at once where it does not).
TEST(Governance, JoinControlIsReadAndTakenAsOnWhereNotSaid) {
  const std::string rule = "<dds><domain_access_rules><domain_rule><domains><id>7</id></domains>";
  EXPECT_TRUE(GovernanceControlsJoin(TextFile(rule + "<enable_join_access_control>true</enable_join_access_control>").path()));
  EXPECT_FALSE(GovernanceControlsJoin(TextFile(rule + "<enable_join_access_control> false </enable_join_access_control>").path()));
  EXPECT_FALSE(GovernanceControlsJoin(TextFile(rule + "<enable_join_access_control>0</enable_join_access_control>").path()));
  EXPECT_TRUE(GovernanceControlsJoin(TextFile(rule).path()));
}

}  // namespace
}  // namespace dronegame::dds
