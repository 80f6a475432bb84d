#include "dronegame/dds/security.h"

#include <filesystem>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <regex>
#include <sstream>

#include "dronegame/dds/node.h"

namespace dronegame::dds {

SecurityFiles SecurityFilesOf(const std::string& dir, const std::string& name) {
  const std::filesystem::path d = std::filesystem::absolute(dir);
  return {(d / "ca.pem").string(), (d / "governance.p7s").string(), (d / name / "cert.pem").string(),
          (d / name / "key.pem").string(), (d / name / "permissions.p7s").string()};
}

std::vector<std::pair<std::string, std::string>> SecurityProperties(const SecurityFiles& f) {
  auto uri = [](const std::string& path) { return "file://" + path; };
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", uri(f.ca)},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(f.certificate)},
      {"dds.sec.auth.builtin.PKI-DH.private_key", uri(f.private_key)},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(f.ca)},
      {"dds.sec.access.builtin.Access-Permissions.governance", uri(f.governance)},
      {"dds.sec.access.builtin.Access-Permissions.permissions", uri(f.permissions)},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

std::string SecurityScript() { return ShareFile("security/make-run-keys.sh"); }

namespace {
/// A file's text ("" if it cannot be read: the caller finds nothing in it).
std::string TextOf(const std::string& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}
}  // namespace

std::string GovernanceDomainOf(const std::string& file) {
  std::smatch m;
  const std::string s = TextOf(file);
  if (std::regex_search(s, m, std::regex("<domains>\\s*<id>\\s*([0-9]+)\\s*</id>"))) return m[1];
  return "";
}

std::vector<PermissionsGrant> GrantsOf(const std::string& file) {
  const std::string s = TextOf(file);
  auto element = [](const std::string& within, const char* name) {
    std::smatch m;
    const std::string tag(name);
    return std::regex_search(within, m, std::regex("<" + tag + ">\\s*([^<]*?)\\s*</" + tag + ">")) ? std::string(m[1])
                                                                                                 : std::string();
  };
  std::vector<PermissionsGrant> grants;
  const std::regex grant_element("<grant[\\s>][\\s\\S]*?</grant>");
  // The allow rules' <domains>: <id>N</id> and <id_range><min>A</min><max>B</max></id_range>,
  // kept as Fast DDS 2.9 keeps them (parse_domain_id_set): an id as (N, 0), a range as (A, B)
  // with a bound left out as 0; and (first, 0) means first alone (Allows).
  const std::regex allow("<allow_rule[\\s>][\\s\\S]*?</allow_rule>");
  const std::regex domains("<domains>([\\s\\S]*?)</domains>");
  const std::regex id("<id>\\s*([0-9]{1,12})\\s*</id>");
  const std::regex range("<id_range>([\\s\\S]*?)</id_range>");
  const auto number = [](const std::string& t) {
    return !t.empty() && t.size() <= 12 && t.find_first_not_of("0123456789") == std::string::npos ? std::stoll(t) : 0LL;
  };
  for (auto it = std::sregex_iterator(s.begin(), s.end(), grant_element); it != std::sregex_iterator(); ++it) {
    const std::string g = it->str();
    PermissionsGrant grant{element(g, "subject_name"), element(g, "not_before"), element(g, "not_after"), {}};
    for (auto a = std::sregex_iterator(g.begin(), g.end(), allow); a != std::sregex_iterator(); ++a) {
      const std::string rule = a->str();
      std::smatch d;
      if (!std::regex_search(rule, d, domains)) continue;
      const std::string in = d[1];
      for (auto i = std::sregex_iterator(in.begin(), in.end(), id); i != std::sregex_iterator(); ++i) {
        grant.allowed_domains.emplace_back(std::stoll((*i)[1]), 0);
      }
      for (auto r = std::sregex_iterator(in.begin(), in.end(), range); r != std::sregex_iterator(); ++r) {
        const std::string within = (*r)[1];
        const std::string lo = element(within, "min"), hi = element(within, "max");
        grant.allowed_domains.emplace_back(number(lo), number(hi));
      }
    }
    grants.push_back(std::move(grant));
  }
  return grants;
}

bool PermissionsGrant::Allows(long long domain) const {
  for (const auto& [first, second] : allowed_domains) {
    if (second == 0 ? domain == first : first <= domain && domain <= second) return true;
  }
  return false;
}

bool GovernanceControlsJoin(const std::string& file) {
  std::smatch m;
  const std::string s = TextOf(file);
  if (!std::regex_search(s, m, std::regex("<enable_join_access_control>\\s*([^<\\s]*)\\s*</enable_join_access_control>"))) {
    return true;  // (not said: taken as controlled, the stricter reading)
  }
  const std::string v = m[1];
  return !(v == "false" || v == "FALSE" || v == "0");
}

long long GrantTime(const std::string& text) {
  std::tm tm{};
  std::istringstream in(text);
  in >> std::get_time(&tm, "%Y-%m-%dT%H:%M:%S");
  if (in.fail()) return -1;
  tm.tm_isdst = -1;
  return static_cast<long long>(std::mktime(&tm));
}

}  // namespace dronegame::dds
