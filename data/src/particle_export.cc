#include "impactfit/data/particle_export.h"

#include <charconv>
#include <cmath>
#include <ostream>

#include "impactfit/core/error.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/text_table.h"

namespace impactfit::data {
namespace {

// Shortest form that reads back to the same double.
std::string Num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general);
  return std::string(buf, r.ptr);
}

void CheckRows(const ParticleRows& p, const std::filesystem::path& path) {
  const std::size_t n = p.radii_m.size();
  if (p.positions_m.size() != n || p.velocities_m_per_s.size() != n)
    throw InputError("cannot write " + path.string() + ": " + std::to_string(p.positions_m.size()) +
                     " positions, " + std::to_string(n) + " radii and " +
                     std::to_string(p.velocities_m_per_s.size()) +
                     " velocities; must be as many of each");
}

// Titles go on one line.
std::string OneLine(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

}  // namespace

std::vector<std::string> TimeSeriesCsvColumns(const TimeSeries& series) {
  std::vector<std::string> names = {"t_s"};
  for (const Channel& c : series.channels) {
    if (c.components == 1) {
      names.push_back(c.name);
      continue;
    }
    for (std::size_t k = 0; k < c.components; ++k)
      names.push_back(c.name + "_" +
                      (c.components == 3 ? std::string(1, "xyz"[k]) : std::to_string(k)));
  }
  return names;
}

void WriteTimeSeriesCsv(const std::filesystem::path& path, const TimeSeries& series) {
  AtomicTextFile file(path);
  std::ostream& out = file.stream();
  const std::vector<std::string> names = TimeSeriesCsvColumns(series);
  for (std::size_t i = 0; i < names.size(); ++i) out << (i ? "," : "") << CsvText(names[i]);
  out << '\n';
  for (std::size_t i = 0; i < series.t_s.size(); ++i) {
    out << Num(series.t_s[i]);
    for (const Channel& c : series.channels)
      for (std::size_t k = 0; k < c.components; ++k)
        out << ',' << Num(c.values.at(i * c.components + k));
    out << '\n';
  }
  file.Commit();
}

void WriteLammpsData(const std::filesystem::path& path, const ParticleRows& p, const LammpsBox& box,
                     double density_kg_per_m3, const std::string& title) {
  CheckRows(p, path);
  const std::size_t n = p.radii_m.size();
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      const auto ku = static_cast<std::size_t>(k);
      if (!(p.positions_m[i][ku] >= box.lo_m[ku] && p.positions_m[i][ku] <= box.hi_m[ku]))
        throw InputError("cannot write " + path.string() + ": particle " + std::to_string(i + 1) +
                         " lies outside the box along " + "xyz"[k]);
    }
  AtomicTextFile file(path);
  std::ostream& out = file.stream();
  out << "LAMMPS data file (atom_style sphere, units si): " << OneLine(title) << "\n\n";
  out << n << " atoms\n1 atom types\n\n";
  const char* axis[3] = {"x", "y", "z"};
  for (std::size_t k = 0; k < 3; ++k)
    out << Num(box.lo_m[k]) << ' ' << Num(box.hi_m[k]) << ' ' << axis[k] << "lo " << axis[k]
        << "hi\n";
  out << "\nAtoms # sphere\n\n";
  for (std::size_t i = 0; i < n; ++i)
    out << i + 1 << " 1 " << Num(2.0 * p.radii_m[i]) << ' ' << Num(density_kg_per_m3) << ' '
        << Num(p.positions_m[i][0]) << ' ' << Num(p.positions_m[i][1]) << ' '
        << Num(p.positions_m[i][2]) << '\n';
  // atom_style sphere reads `id vx vy vz wx wy wz`; the grains do not rotate.
  out << "\nVelocities\n\n";
  for (std::size_t i = 0; i < n; ++i)
    out << i + 1 << ' ' << Num(p.velocities_m_per_s[i][0]) << ' ' << Num(p.velocities_m_per_s[i][1])
        << ' ' << Num(p.velocities_m_per_s[i][2]) << " 0 0 0\n";
  file.Commit();
}

void WriteVtkParticles(const std::filesystem::path& path, const ParticleRows& p,
                       const std::string& title) {
  CheckRows(p, path);
  const std::size_t n = p.radii_m.size();
  AtomicTextFile file(path);
  std::ostream& out = file.stream();
  out << "# vtk DataFile Version 3.0\n" << OneLine(title).substr(0, 255) << "\nASCII\n";
  out << "DATASET POLYDATA\nPOINTS " << n << " double\n";
  for (const auto& x : p.positions_m) out << Num(x[0]) << ' ' << Num(x[1]) << ' ' << Num(x[2]) << '\n';
  out << "VERTICES " << n << ' ' << 2 * n << '\n';
  for (std::size_t i = 0; i < n; ++i) out << "1 " << i << '\n';
  out << "POINT_DATA " << n << "\nSCALARS radius double 1\nLOOKUP_TABLE default\n";
  for (double r : p.radii_m) out << Num(r) << '\n';
  out << "VECTORS velocity double\n";
  for (const auto& v : p.velocities_m_per_s)
    out << Num(v[0]) << ' ' << Num(v[1]) << ' ' << Num(v[2]) << '\n';
  file.Commit();
}

}  // namespace impactfit::data
