// Export formats for other tools (all written atomically, atomic_file.h):
// - time-series CSV: t_s and every channel, one column per component of a
//   vector channel (obstacle_force_N_x, _y, _z; _0, _1, ... when not 3);
//   the header names each column as the dataset does, the unit in the name
//   (t_s, force_kN_per_m: the header convention of `predict`); full double
//   precision (shortest round-trip form);
// - LAMMPS data file for `atom_style sphere` (LAMMPS and LIGGGHTS read it with
//   read_data): box bounds, one atom type, "Atoms # sphere" rows
//   `id type diameter density x y z` and a "Velocities" section
//   `id vx vy vz wx wy wz` (angular velocities 0: the grains do not rotate),
//   SI values (use `units si`);
// - legacy VTK POLYDATA (ASCII) of the particles for ParaView: points, one
//   vertex cell per particle, point data `radius` (m) and `velocity` (m/s).
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "impactfit/data/dataset.h"

namespace impactfit::data {

// Particles as plain rows (positions, radii, velocities of equal length).
struct ParticleRows {
  std::vector<std::array<double, 3>> positions_m;
  std::vector<double> radii_m;
  std::vector<std::array<double, 3>> velocities_m_per_s;
};

void WriteTimeSeriesCsv(const std::filesystem::path& path, const TimeSeries& series);
// The header of that CSV.
std::vector<std::string> TimeSeriesCsvColumns(const TimeSeries& series);

struct LammpsBox {
  std::array<double, 3> lo_m{0, 0, 0};
  std::array<double, 3> hi_m{0, 0, 0};
};

// Throws InputError if a particle lies outside the box or rows disagree.
void WriteLammpsData(const std::filesystem::path& path, const ParticleRows& particles,
                     const LammpsBox& box, double density_kg_per_m3, const std::string& title);

void WriteVtkParticles(const std::filesystem::path& path, const ParticleRows& particles,
                       const std::string& title);

}  // namespace impactfit::data
