#include "impactfit/data/campaign_index.h"

#include <charconv>

#include "impactfit/data/atomic_file.h"

namespace impactfit::data {
namespace {

std::string Num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general);
  return std::string(buf, r.ptr);
}
std::string Opt(const std::optional<double>& v) { return v ? Num(*v) : std::string(); }
std::string Text(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return q + '"';
}

}  // namespace

void WriteCampaignIndex(const std::filesystem::path& path, const std::vector<CampaignIndexRow>& rows) {
  AtomicTextFile file(path);
  auto& out = file.stream();
  out << kCampaignIndexHeader << '\n';
  for (const auto& r : rows) {
    const CampaignCase& c = r.inputs;
    out << Text(c.id) << ',' << Text(c.tag) << ',' << Num(c.h0_m) << ',' << Num(c.alpha0_deg) << ','
        << Num(c.u0_m_per_s) << ',' << Num(c.n0) << ',' << Num(c.L_m) << ',' << Text(r.status) << ','
        << Opt(r.wall_s) << ',' << Opt(r.f_max_kN_per_m) << ',' << Opt(r.f_res_kN_per_m) << ','
        << Text(r.file) << '\n';
  }
  file.Commit();
}

}  // namespace impactfit::data
