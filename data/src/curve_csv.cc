#include "impactfit/data/curve_csv.h"

#include <charconv>
#include <iostream>
#include <sstream>

#include "impactfit/core/error.h"
#include "impactfit/data/atomic_file.h"

namespace impactfit::data {
namespace {

std::string Shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

void Csv(std::ostream& out, const DesignCurve& c) {
  const fit::Curve& k = *c.curve;
  const bool band = c.f_lo && c.f_hi;
  const bool design = c.contact_height_m && c.moment_kNm_per_m;
  out << "t_s,force_kN_per_m";
  if (band) out << ",f_lo_kN_per_m,f_hi_kN_per_m";
  if (design) out << ",contact_height_m,resultant_height_m,overturning_moment_kNm_per_m";
  out << '\n';
  for (std::size_t i = 0; i < k.t_s.size(); ++i) {
    out << Shortest(k.t_s[i]) << ',' << Shortest(k.force_kN_per_m[i]);
    if (band) out << ',' << Shortest((*c.f_lo)[i]) << ',' << Shortest((*c.f_hi)[i]);
    if (design) {
      const double f = k.force_kN_per_m[i], m = (*c.moment_kNm_per_m)[i];
      out << ',' << Shortest((*c.contact_height_m)[i]) << ','
          << (f > 0 ? Shortest(m / f) : std::string("0")) << ',' << Shortest(m);
    }
    out << '\n';
  }
}

void AbaqusAmplitude(std::ostream& out, const std::string& name, const fit::Curve& k,
                     const std::vector<double>& v) {
  out << "*AMPLITUDE, NAME=" << name << ", DEFINITION=TABULAR, VALUE=ABSOLUTE\n";
  for (std::size_t i = 0; i < k.t_s.size(); ++i) {
    out << Shortest(k.t_s[i]) << ", " << Shortest(v[i]);
    out << ((i % 4 == 3 || i + 1 == k.t_s.size()) ? "\n" : ", ");
  }
}

void Abaqus(std::ostream& out, const DesignCurve& c) {
  out << "** ImpactFit: impact force per unit width of barrier [kN/m] against time [s]\n";
  if (!c.title.empty()) out << "** " << c.title << '\n';
  AbaqusAmplitude(out, "IMPACT_FORCE", *c.curve, c.curve->force_kN_per_m);
  if (c.f_lo && c.f_hi) {
    AbaqusAmplitude(out, "IMPACT_FORCE_LO", *c.curve, *c.f_lo);
    AbaqusAmplitude(out, "IMPACT_FORCE_HI", *c.curve, *c.f_hi);
  }
}

void Column(const std::filesystem::path& p, const std::vector<double>& v) {
  AtomicTextFile f(p);
  for (double x : v) f.stream() << Shortest(x) << '\n';
  f.Commit();
}

}  // namespace

std::vector<std::filesystem::path> WriteDesignCurve(const std::filesystem::path& path,
                                                    CurveFormat format, const DesignCurve& c) {
  if (path == "-") {
    if (format == CurveFormat::kOpenSees)
      throw InputError("-o = -: the opensees format writes several files; give a file name");
    if (format == CurveFormat::kCsv) Csv(std::cout, c);
    else Abaqus(std::cout, c);
    std::cout.flush();
    return {};
  }
  if (format == CurveFormat::kCsv || format == CurveFormat::kAbaqus) {
    AtomicTextFile file(path);
    if (format == CurveFormat::kCsv) Csv(file.stream(), c);
    else Abaqus(file.stream(), c);
    file.Commit();
    return {path};
  }
  // OpenSees: the Tcl commands and one file per series beside them.
  std::filesystem::path stem = path;
  stem.replace_extension();
  const auto beside = [&stem](const char* suffix) {
    return std::filesystem::path(stem.string() + suffix);
  };
  std::vector<std::filesystem::path> written;
  Column(beside("_time.txt"), c.curve->t_s);
  written.push_back(beside("_time.txt"));
  Column(beside("_force.txt"), c.curve->force_kN_per_m);
  written.push_back(beside("_force.txt"));
  const bool band = c.f_lo && c.f_hi;
  if (band) {
    Column(beside("_force_lo.txt"), *c.f_lo);
    Column(beside("_force_hi.txt"), *c.f_hi);
    written.push_back(beside("_force_lo.txt"));
    written.push_back(beside("_force_hi.txt"));
  }
  AtomicTextFile tcl(path);
  auto& out = tcl.stream();
  const auto name = [](const std::filesystem::path& p) { return p.filename().string(); };
  out << "# ImpactFit: impact force per unit width of barrier [kN/m] against time [s]\n";
  if (!c.title.empty()) out << "# " << c.title << '\n';
  out << "# source this file from the folder it is in\n";
  out << "timeSeries Path 1 -fileTime " << name(beside("_time.txt")) << " -filePath "
      << name(beside("_force.txt")) << " -factor 1.0\n";
  if (band) {
    out << "timeSeries Path 2 -fileTime " << name(beside("_time.txt")) << " -filePath "
        << name(beside("_force_lo.txt")) << " -factor 1.0\n";
    out << "timeSeries Path 3 -fileTime " << name(beside("_time.txt")) << " -filePath "
        << name(beside("_force_hi.txt")) << " -factor 1.0\n";
  }
  tcl.Commit();
  written.push_back(path);
  return written;
}

}  // namespace impactfit::data
