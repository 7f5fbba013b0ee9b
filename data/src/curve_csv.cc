#include "impactfit/data/curve_csv.h"

#include <charconv>

#include "impactfit/data/atomic_file.h"

namespace impactfit::data {

void WriteCurveCsv(const std::filesystem::path& path, const fit::Curve& curve) {
  AtomicTextFile file(path);
  auto& out = file.stream();
  out << "t_s,force_kN_per_m\n";
  char buf[64];
  for (std::size_t i = 0; i < curve.t_s.size(); ++i) {
    auto r = std::to_chars(buf, buf + sizeof buf, curve.t_s[i]);
    *r.ptr++ = ',';
    r = std::to_chars(r.ptr, buf + sizeof buf, curve.force_kN_per_m[i]);
    *r.ptr++ = '\n';
    out.write(buf, r.ptr - buf);
  }
  file.Commit();
}

}  // namespace impactfit::data
