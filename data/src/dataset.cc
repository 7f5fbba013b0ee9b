#include "impactfit/data/dataset.h"

#include <cmath>
#include <ctime>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "hdf5_util.h"
#include "impactfit/core/error.h"
#include "impactfit/core/version.h"
#include "impactfit/data/atomic_file.h"

namespace impactfit::data {
namespace fs = std::filesystem;

namespace {

std::string Num(double x) {
  std::ostringstream s;
  s.precision(10);
  s << x;
  return s.str();
}

bool ValidName(std::string_view name) {
  if (name.empty() || name.size() > 200) return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '-';
    if (!ok) return false;
  }
  return true;
}

void ValidateSeries(const TimeSeries& s, const std::string& group, bool require_force,
                    Violations* v) {
  if (s.t_s.empty()) {
    v->Add(group + "/t_s: empty; must hold at least one sample");
    return;
  }
  for (std::size_t i = 0; i < s.t_s.size(); ++i) {
    if (!std::isfinite(s.t_s[i])) {
      v->Add(group + "/t_s[" + std::to_string(i) + "] = " + Num(s.t_s[i]) +
                   "; must be finite");
      break;
    }
    if (i > 0 && !(s.t_s[i] > s.t_s[i - 1])) {
      v->Add(group + "/t_s[" + std::to_string(i) + "] = " + Num(s.t_s[i]) + "; must be > " +
                   group + "/t_s[" + std::to_string(i - 1) + "] = " + Num(s.t_s[i - 1]) +
                   " (strictly increasing)");
      break;
    }
  }
  std::set<std::string, std::less<>> seen;
  for (const Channel& c : s.channels) {
    const std::string where = group + "/" + c.name;
    if (!ValidName(c.name) || c.name == "t_s")
      v->Add(group + " channel name \"" + c.name +
                   "\"; must be non-empty letters, digits, '_', '.', '-' and not t_s");
    if (!seen.insert(c.name).second) v->Add(where + ": duplicate channel name");
    if (c.unit.empty()) v->Add(where + " unit = \"\"; must name the unit (\"1\" if none)");
    if (c.components == 0 || c.components > 16)
      v->Add(where + " components = " + std::to_string(c.components) + "; must be in 1..16");
    else if (c.values.size() != s.t_s.size() * c.components)
      v->Add(where + " has " + std::to_string(c.values.size()) + " values; must have " +
                   std::to_string(s.t_s.size() * c.components) + " (samples x components)");
  }
  if (require_force) {
    const Channel* f = s.Find(kForceChannel);
    if (f == nullptr) {
      v->Add(group + "/" + kForceChannel + ": missing; the force channel is required");
    } else {
      if (f->unit != "kN/m")
        v->Add(group + "/" + kForceChannel + " unit = \"" + f->unit + "\"; must be \"kN/m\"");
      if (f->components != 1)
        v->Add(group + "/" + kForceChannel +
                     " components = " + std::to_string(f->components) + "; must be 1");
      for (std::size_t i = 0; i < f->values.size(); ++i) {
        if (!std::isfinite(f->values[i])) {
          v->Add(group + "/" + kForceChannel + "[" + std::to_string(i) +
                       "] = " + Num(f->values[i]) + "; must be finite");
          break;
        }
      }
    }
  }
}

void ValidateParticles(const std::optional<ParticleState>& p, const std::string& group,
                       Violations* v) {
  if (!p) return;
  const std::size_t n = p->radii_m.size();
  if (n == 0) v->Add(group + "/radii_m: empty; omit the group instead");
  if (p->positions_m.size() != n)
    v->Add(group + "/positions_m has " + std::to_string(p->positions_m.size()) +
                 " rows; must have one per radius (" + std::to_string(n) + ")");
  if (p->velocities_m_per_s.size() != n)
    v->Add(group + "/velocities_m_per_s has " + std::to_string(p->velocities_m_per_s.size()) +
                 " rows; must have one per radius (" + std::to_string(n) + ")");
  if (!std::isfinite(p->time_s))
    v->Add(group + " time_s = " + Num(p->time_s) + "; must be finite");
}

void ValidateConfig(const ConfigMap& m, const std::string& where, Violations* v) {
  for (const auto& [key, value] : m) {
    if (!ValidName(key))
      v->Add(where + " key \"" + key +
                   "\"; must be non-empty letters, digits, '_', '.', '-'");
    if (const auto* d = std::get_if<double>(&value); d != nullptr && std::isnan(*d))
      v->Add(where + "/" + key + " = nan; must be a number");
  }
}

}  // namespace

const char* ToString(DatasetSource s) {
  switch (s) {
    case DatasetSource::kDem:
      return "dem";
    case DatasetSource::kFlume:
      return "flume";
    case DatasetSource::kField:
      return "field";
    case DatasetSource::kSynthetic:
      return "synthetic";
  }
  return "unknown";
}

std::optional<DatasetSource> ParseDatasetSource(std::string_view s) {
  if (s == "dem") return DatasetSource::kDem;
  if (s == "flume") return DatasetSource::kFlume;
  if (s == "field") return DatasetSource::kField;
  if (s == "synthetic") return DatasetSource::kSynthetic;
  return std::nullopt;
}

std::string ToString(const ConfigValue& v) {
  if (const auto* i = std::get_if<std::int64_t>(&v)) return std::to_string(*i);
  if (const auto* d = std::get_if<double>(&v)) return Num(*d);
  return std::get<std::string>(v);
}

fit::ImpactCase CaseInputs::ToImpactCase() const {
  fit::ImpactCase c;
  c.h0_m = h0_m;
  c.alpha0_deg = alpha0_deg;
  c.u0_m_per_s = u0_m_per_s;
  c.n0 = n0;
  c.L_m = L_m;
  c.D_m = D_m;
  c.rho_s_kg_per_m3 = rho_s_kg_per_m3;
  return c;
}

Violations Dataset::Validate() const {
  Violations v;
  if (!id.empty() && id.size() > 200) v.Add("id: longer than 200 characters");
  v.Append(inputs.ToImpactCase().Validate(), "case ");
  if (inputs.width_m && !(*inputs.width_m > 0.0 && std::isfinite(*inputs.width_m)))
    v.Add("case width = " + Num(*inputs.width_m) + "; must be a finite number > 0 (m)");
  ValidateConfig(config, "config", &v);
  ValidateSeries(series, "time_series", true, &v);
  if (raw_series) ValidateSeries(*raw_series, "raw_time_series", false, &v);
  if (deposit) {
    if (deposit->x_m.empty()) v.Add("deposit/x_m: empty; omit the deposit instead");
    if (deposit->x_m.size() != deposit->z_m.size())
      v.Add("deposit/z_m has " + std::to_string(deposit->z_m.size()) +
                  " values; must have as many as deposit/x_m (" +
                  std::to_string(deposit->x_m.size()) + ")");
  }
  if (h_res_m && !std::isfinite(*h_res_m))
    v.Add("h_res_m = " + Num(*h_res_m) + "; must be finite");
  ValidateParticles(packing, "initial_packing", &v);
  ValidateParticles(final_state, "final_state", &v);
  for (std::size_t i = 0; i < provenance.size(); ++i) {
    const std::string where = "provenance[" + std::to_string(i) + "]";
    if (!ValidName(provenance[i].step))
      v.Add(where + " step = \"" + provenance[i].step +
                  "\"; must be non-empty letters, digits, '_', '.', '-'");
    ValidateConfig(provenance[i].parameters, where + " parameters", &v);
  }
  return v;
}

std::string NowUtcIso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// ---------------------------------------------------------------- writing

namespace {

std::vector<double> Flatten(const std::vector<std::array<double, 3>>& rows) {
  std::vector<double> out;
  out.reserve(rows.size() * 3);
  for (const auto& r : rows) out.insert(out.end(), r.begin(), r.end());
  return out;
}

// `long_name` of an array: what it is, with its unit (a plot's axis label).
std::string LongName(const std::string& name, const std::string& unit) {
  static const std::map<std::string, std::string, std::less<>> kKnown = {
      {"t_s", "time t"},
      {kForceChannel, "force on the obstacle per unit width f (normal, +x)"},
      {kContactHeightChannel, "contact height on the obstacle h"},
      {kCoordinationChannel, "coordination number Z near the obstacle"},
      {kKineticEnergyChannel, "kinetic energy of the grains"},
      {kEnergyAuditChannel, "energy audit closure error (relative)"},
      {"obstacle_force_N", "force of the grains on the obstacle (x, y, z)"},
      {"base_force_N", "force of the grains on the base (x, y, z)"},
      {"flow_depth_m", "flow depth"},
      {"velocity_m_per_s", "flow velocity"},
      {"x_m", "distance along the flow from the obstacle x"},
      {"z_m", "deposit free-surface height z"},
      {"positions_m", "grain centres (x, y, z)"},
      {"radii_m", "grain radii"},
      {"velocities_m_per_s", "grain velocities (x, y, z)"},
      {"component", "vector component: 0 = x, 1 = y, 2 = z"},
  };
  std::string what;
  if (const auto it = kKnown.find(name); it != kKnown.end()) {
    what = it->second;
  } else if (name.starts_with("load_cell_")) {
    what = "load cell " + name.substr(10) + " per unit width";
  } else {
    what = name;
  }
  return what + " (" + unit + ")";
}

void WriteArray(hid_t loc, const std::string& name, const std::vector<double>& values,
                std::size_t rows, std::size_t cols, const std::string& unit,
                const std::string& source_unit, const h5::Where& w) {
  h5::WriteArray(loc, name, values, rows, cols, unit, source_unit, LongName(name, unit), w);
}

// The dimension scale of the x y z columns of the vector channels, at the
// root (a child of /time_series would read as a channel).
constexpr const char* kComponentScale = "component";

bool HasVectors(const TimeSeries& s) {
  for (const Channel& c : s.channels)
    if (c.components == 3) return true;
  return false;
}

// A time series is a NeXus NXdata group: the force is the signal, t_s its
// axis and the dimension scale of dimension 0 of every channel.
void WriteSeries(hid_t file, const std::string& name, const TimeSeries& s, const h5::Where& root) {
  h5::Handle g = h5::CreateGroup(file, name, root);
  const h5::Where w{root.file, "/" + name};
  WriteArray(g.get(), "t_s", s.t_s, s.t_s.size(), 1, "s", "", w);
  std::vector<std::string> channels, vectors;
  std::string signal;
  for (const Channel& c : s.channels) {
    WriteArray(g.get(), c.name, c.values, s.t_s.size(), c.components, c.unit, c.source_unit, w);
    channels.push_back(c.name);
    if (c.components == 3) vectors.push_back(c.name);
    if (signal.empty() && c.components == 1) signal = c.name;
  }
  if (s.Find(kForceChannel) != nullptr) signal = kForceChannel;
  h5::MakeDimensionScale(g.get(), "t_s", w);
  h5::AttachDimensionScale(g.get(), "t_s", channels, 0, w);
  h5::AttachDimensionScale(g.get(), std::string("/") + kComponentScale, vectors, 1, w);
  h5::WriteAttr(g.get(), "NX_class", std::string("NXdata"), w);
  if (!signal.empty()) h5::WriteAttr(g.get(), "signal", signal, w);
  h5::WriteAttr(g.get(), "axes", std::string("t_s"), w);
  h5::WriteAttr(g.get(), "t_s_indices", std::int64_t{0}, w);
}

void WriteParticles(hid_t file, const std::string& name, const ParticleState& p,
                    const h5::Where& root) {
  h5::Handle g = h5::CreateGroup(file, name, root);
  const h5::Where w{root.file, "/" + name};
  const std::size_t n = p.radii_m.size();
  WriteArray(g.get(), "positions_m", Flatten(p.positions_m), n, 3, "m", "", w);
  WriteArray(g.get(), "radii_m", p.radii_m, n, 1, "m", "", w);
  WriteArray(g.get(), "velocities_m_per_s", Flatten(p.velocities_m_per_s), n, 3, "m/s", "", w);
  h5::WriteAttr(g.get(), "NX_class", std::string("NXcollection"), w);
  h5::WriteAttr(g.get(), "time_s", p.time_s, w);
}

void WriteAttrs(hid_t loc, const ConfigMap& m, const h5::Where& w) {
  for (const auto& [key, value] : m) h5::WriteAttr(loc, key, value, w);
}

}  // namespace

// The file is built in memory (HDF5's core driver, no backing store) and
// its image is written through AtomicFile: HDF5 itself never writes to
// disk, so a full disk or an I/O error is one clean error of AtomicFile and
// no HDF5 handle is left open behind it.
struct DatasetWriter::Impl {
  AtomicFile file;  // declared first: destroyed last, after the HDF5 handle is closed
  h5::Handle hfile;
  bool written = false;
  explicit Impl(fs::path destination) : file(std::move(destination)) {}
  h5::Where Root() const { return {file.destination().string(), "/"}; }
  // Flushes the in-memory file and writes its image to the temporary file.
  void WriteImage() {
    const hid_t f = hfile.get();
    if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0)
      throw std::runtime_error("cannot write " + Root().file + ": flush failed (HDF5: " +
                               h5::TakeErrorMessage() + ")");
    const ssize_t size = H5Fget_file_image(f, nullptr, 0);
    if (size < 0)
      throw std::runtime_error("cannot write " + Root().file + ": no file image (HDF5: " +
                               h5::TakeErrorMessage() + ")");
    std::vector<char> image(static_cast<std::size_t>(size));
    if (H5Fget_file_image(f, image.data(), image.size()) != size)
      throw std::runtime_error("cannot write " + Root().file + ": no file image (HDF5: " +
                               h5::TakeErrorMessage() + ")");
    file.Write(image.data(), image.size());
  }
};

DatasetWriter::DatasetWriter(fs::path destination) {
  std::lock_guard lock(h5::Mutex());
  h5::SilenceErrorStack();
  impl_ = std::make_unique<Impl>(std::move(destination));
  h5::Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  if (fapl.valid() && H5Pset_fapl_core(fapl.get(), std::size_t{1} << 20, 0) >= 0)
    impl_->hfile = h5::Handle(H5Fcreate(impl_->file.temp_path().c_str(), H5F_ACC_TRUNC,
                                        H5P_DEFAULT, fapl.get()),
                              H5Fclose);
  if (!impl_->hfile.valid()) {
    const std::string cause = h5::TakeErrorMessage();
    throw std::runtime_error("cannot write " + impl_->file.destination().string() +
                             ": cannot create the HDF5 file in memory" +
                             (cause.empty() ? "" : " (HDF5: " + cause + ")"));
  }
}

DatasetWriter::~DatasetWriter() {
  std::lock_guard lock(h5::Mutex());
  impl_.reset();  // closes the file, then removes the temporary unless committed
}

const fs::path& DatasetWriter::temp_path() const { return impl_->file.temp_path(); }
const fs::path& DatasetWriter::destination() const { return impl_->file.destination(); }

void DatasetWriter::Write(const Dataset& ds) {
  std::lock_guard lock(h5::Mutex());
  if (impl_->written) throw std::logic_error("DatasetWriter::Write called twice");
  if (!impl_->hfile.valid()) throw std::logic_error("DatasetWriter::Write after Commit");
  if (const Violations bad = ds.Validate(); !bad.empty())
    throw InputError("cannot write " + destination().string() + ": invalid dataset: " + bad.Joined());
  const hid_t f = impl_->hfile.get();
  const h5::Where root = impl_->Root();
  h5::WriteAttr(f, "schema", std::string(kDatasetSchema), root);
  h5::WriteAttr(f, "schema_version", kDatasetSchemaVersion, root);
  h5::WriteAttr(f, "tool_version", std::string(kVersion), root);
  h5::WriteAttr(f, "git_revision", std::string(kGitRevision), root);
  h5::WriteAttr(f, "created_utc", NowUtcIso8601(), root);
  h5::WriteAttr(f, "id", ds.id, root);
  h5::WriteAttr(f, "source", std::string(ToString(ds.source)), root);
  h5::WriteAttr(f, "stop_reason", ds.stop_reason, root);
  if (ds.h_res_m) h5::WriteAttr(f, "h_res_m", *ds.h_res_m, root);
  // NeXus: the file is one entry; its default plot is the time series.
  h5::WriteAttr(f, "NX_class", std::string("NXentry"), root);
  h5::WriteAttr(f, "default", std::string("time_series"), root);

  {
    h5::Handle g = h5::CreateGroup(f, "config", root);
    WriteAttrs(g.get(), ds.config, {root.file, "/config"});
  }
  {
    h5::Handle g = h5::CreateGroup(f, "case", root);
    const h5::Where w{root.file, "/case"};
    const CaseInputs& in = ds.inputs;
    h5::WriteAttr(g.get(), "h0_m", in.h0_m, w);
    h5::WriteAttr(g.get(), "alpha0_deg", in.alpha0_deg, w);
    h5::WriteAttr(g.get(), "u0_m_per_s", in.u0_m_per_s, w);
    h5::WriteAttr(g.get(), "n0", in.n0, w);
    h5::WriteAttr(g.get(), "rho_s_kg_per_m3", in.rho_s_kg_per_m3, w);
    if (in.L_m) h5::WriteAttr(g.get(), "L_m", *in.L_m, w);
    if (in.width_m) h5::WriteAttr(g.get(), "width_m", *in.width_m, w);
    if (in.D_m) h5::WriteAttr(g.get(), "D_m", *in.D_m, w);
  }
  if (HasVectors(ds.series) || (ds.raw_series && HasVectors(*ds.raw_series))) {
    WriteArray(f, kComponentScale, {0.0, 1.0, 2.0}, 3, 1, "1", "", root);
    h5::MakeDimensionScale(f, kComponentScale, root);
  }
  WriteSeries(f, "time_series", ds.series, root);
  if (ds.raw_series) WriteSeries(f, "raw_time_series", *ds.raw_series, root);
  if (ds.deposit) {
    h5::Handle g = h5::CreateGroup(f, "deposit", root);
    const h5::Where w{root.file, "/deposit"};
    WriteArray(g.get(), "x_m", ds.deposit->x_m, ds.deposit->x_m.size(), 1, "m", "", w);
    WriteArray(g.get(), "z_m", ds.deposit->z_m, ds.deposit->z_m.size(), 1, "m", "", w);
    h5::MakeDimensionScale(g.get(), "x_m", w);
    h5::AttachDimensionScale(g.get(), "x_m", {"z_m"}, 0, w);
    h5::WriteAttr(g.get(), "NX_class", std::string("NXdata"), w);
    h5::WriteAttr(g.get(), "signal", std::string("z_m"), w);
    h5::WriteAttr(g.get(), "axes", std::string("x_m"), w);
    h5::WriteAttr(g.get(), "x_m_indices", std::int64_t{0}, w);
  }
  if (ds.packing) WriteParticles(f, "initial_packing", *ds.packing, root);
  if (ds.final_state) WriteParticles(f, "final_state", *ds.final_state, root);
  {
    h5::Handle g = h5::CreateGroup(f, "provenance", root);
    for (std::size_t i = 0; i < ds.provenance.size(); ++i) {
      std::string name = std::to_string(i);
      name.insert(0, name.size() < 3 ? 3 - name.size() : 0, '0');
      const h5::Where w{root.file, "/provenance/" + name};
      h5::Handle step = h5::CreateGroup(g.get(), name, {root.file, "/provenance"});
      h5::WriteAttr(step.get(), "step", ds.provenance[i].step, w);
      h5::Handle params = h5::CreateGroup(step.get(), "parameters", w);
      WriteAttrs(params.get(), ds.provenance[i].parameters, {root.file, w.path + "/parameters"});
    }
  }
  impl_->WriteImage();  // what an interrupted write leaves: everything but the mark
  impl_->written = true;
}

void DatasetWriter::Commit() {
  std::lock_guard lock(h5::Mutex());
  if (!impl_->written) throw std::logic_error("DatasetWriter::Commit before Write");
  const h5::Where root = impl_->Root();
  // The completeness mark goes last: a file without it was interrupted.
  h5::WriteAttr(impl_->hfile.get(), "complete", std::int64_t{1}, root);
  impl_->WriteImage();
  if (!impl_->hfile.Close())
    throw std::runtime_error("cannot write " + root.file +
                             ": closing the HDF5 file failed (HDF5: " + h5::TakeErrorMessage() +
                             ")");
  impl_->file.Commit();
}

void WriteDataset(const fs::path& path, const Dataset& dataset) {
  DatasetWriter w(path);
  w.Write(dataset);
  w.Commit();
}

// ---------------------------------------------------------------- reading

namespace {

[[noreturn]] void Reject(const std::string& file, const std::string& what) {
  throw InputError(file + ": " + what);
}

TimeSeries ReadSeries(hid_t file, const std::string& name, const std::string& path) {
  const h5::Where root{path, "/"};
  h5::Handle g = h5::OpenGroup(file, name, root);
  const h5::Where w{path, "/" + name};
  TimeSeries s;
  h5::Array t = h5::ReadArray(g.get(), "t_s", w);
  if (t.cols != 1) Reject(path, "HDF5 path /" + name + "/t_s: must be one-dimensional");
  if (t.unit != "s")
    Reject(path, "HDF5 path /" + name + "/t_s unit = \"" + t.unit + "\"; must be \"s\"");
  s.t_s = std::move(t.values);
  for (const std::string& child : h5::ChildNames(g.get(), w)) {
    if (child == "t_s") continue;
    h5::Array a = h5::ReadArray(g.get(), child, w);
    if (a.rows != s.t_s.size())
      Reject(path, "HDF5 path /" + name + "/" + child + " has " + std::to_string(a.rows) +
                       " rows; must have one per time sample (" + std::to_string(s.t_s.size()) +
                       ")");
    s.channels.push_back(
        {child, std::move(a.unit), a.cols, std::move(a.values), std::move(a.source_unit)});
  }
  return s;
}

std::vector<std::array<double, 3>> Rows3(const h5::Array& a, const std::string& file,
                                         const std::string& where) {
  if (a.cols != 3) Reject(file, "HDF5 path " + where + ": must have 3 columns (x, y, z)");
  std::vector<std::array<double, 3>> out(a.rows);
  for (std::size_t i = 0; i < a.rows; ++i)
    out[i] = {a.values[3 * i], a.values[3 * i + 1], a.values[3 * i + 2]};
  return out;
}

ParticleState ReadParticles(hid_t file, const std::string& name, const std::string& path) {
  h5::Handle g = h5::OpenGroup(file, name, {path, "/"});
  const h5::Where w{path, "/" + name};
  ParticleState p;
  p.positions_m = Rows3(h5::ReadArray(g.get(), "positions_m", w), path, w.path + "/positions_m");
  p.radii_m = h5::ReadArray(g.get(), "radii_m", w).values;
  p.velocities_m_per_s = Rows3(h5::ReadArray(g.get(), "velocities_m_per_s", w), path,
                               w.path + "/velocities_m_per_s");
  // Files written before the attribute existed hold the packing at t = 0.
  if (const auto t = h5::ReadOptionalNumberAttr(g.get(), "time_s", w)) p.time_s = *t;
  return p;
}

ConfigMap ReadAttrs(hid_t loc, const h5::Where& w) {
  ConfigMap m;
  for (const std::string& name : h5::AttrNames(loc, w)) m[name] = h5::ReadAttr(loc, name, w);
  return m;
}

// Opens the file and checks signature, schema, version and completeness.
h5::Handle OpenChecked(const fs::path& p) {
  const std::string path = p.string();
  std::error_code ec;
  if (!fs::exists(p, ec)) Reject(path, "cannot open dataset: no such file");
  if (!fs::is_regular_file(p, ec)) Reject(path, "cannot open dataset: not a regular file");
  const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
  if (is_hdf5 == 0) {
    h5::TakeErrorMessage();
    Reject(path, "not an HDF5 file (no HDF5 signature); expected an ImpactFit dataset (.h5)");
  }
  if (is_hdf5 < 0) Reject(path, "cannot open dataset (HDF5: " + h5::TakeErrorMessage() + ")");
  h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!f.valid())
    Reject(path, "corrupt or truncated HDF5 file (HDF5: " + h5::TakeErrorMessage() + ")");
  const hid_t fid = f.get();
  const h5::Where root{path, "/"};

  if (!h5::AttrExists(fid, "schema"))
    Reject(path, "not an ImpactFit dataset (HDF5 path / has no attribute schema)");
  const std::string schema = h5::ReadStringAttr(fid, "schema", root);
  if (schema != kDatasetSchema)
    Reject(path, "not an ImpactFit dataset (HDF5 path / attribute schema = \"" + schema +
                     "\", expected \"" + kDatasetSchema + "\")");
  const double version = h5::ReadNumberAttr(fid, "schema_version", root);
  if (version > static_cast<double>(kDatasetSchemaVersion))
    Reject(path, "dataset schema version " + Num(version) + " is newer than this tool reads (" +
                     std::to_string(kDatasetSchemaVersion) + "); update ImpactFit");
  if (version != static_cast<double>(kDatasetSchemaVersion))
    Reject(path, "HDF5 path / attribute schema_version = " + Num(version) + "; must be " +
                     std::to_string(kDatasetSchemaVersion));
  if (!h5::AttrExists(fid, "complete") || h5::ReadNumberAttr(fid, "complete", root) != 1.0)
    Reject(path,
           "incomplete dataset (HDF5 path / has no attribute complete = 1): the write "
           "was interrupted; rerun the case");
  return f;
}

}  // namespace

bool IsCompleteDataset(const fs::path& p, std::string* why) {
  std::lock_guard lock(h5::Mutex());
  h5::SilenceErrorStack();
  try {
    OpenChecked(p);
    return true;
  } catch (const InputError& e) {
    if (why != nullptr) *why = e.what();
    return false;
  }
}

Dataset ReadDataset(const fs::path& p) {
  std::lock_guard lock(h5::Mutex());
  h5::SilenceErrorStack();
  const std::string path = p.string();
  h5::Handle f = OpenChecked(p);
  const hid_t fid = f.get();
  const h5::Where root{path, "/"};

  Dataset ds;
  ds.tool_version = h5::ReadStringAttr(fid, "tool_version", root);
  ds.git_revision = h5::ReadStringAttr(fid, "git_revision", root);
  ds.created_utc = h5::ReadStringAttr(fid, "created_utc", root);
  ds.id = h5::ReadStringAttr(fid, "id", root);
  const std::string source = h5::ReadStringAttr(fid, "source", root);
  const auto parsed = ParseDatasetSource(source);
  if (!parsed)
    Reject(path, "HDF5 path / attribute source = \"" + source +
                     "\"; must be dem, flume, field or synthetic");
  ds.source = *parsed;
  ds.stop_reason = h5::ReadStringAttr(fid, "stop_reason", root);
  ds.h_res_m = h5::ReadOptionalNumberAttr(fid, "h_res_m", root);
  {
    h5::Handle g = h5::OpenGroup(fid, "config", root);
    ds.config = ReadAttrs(g.get(), {path, "/config"});
  }
  {
    h5::Handle g = h5::OpenGroup(fid, "case", root);
    const h5::Where w{path, "/case"};
    ds.inputs.h0_m = h5::ReadNumberAttr(g.get(), "h0_m", w);
    ds.inputs.alpha0_deg = h5::ReadNumberAttr(g.get(), "alpha0_deg", w);
    ds.inputs.u0_m_per_s = h5::ReadNumberAttr(g.get(), "u0_m_per_s", w);
    ds.inputs.n0 = h5::ReadNumberAttr(g.get(), "n0", w);
    ds.inputs.rho_s_kg_per_m3 = h5::ReadNumberAttr(g.get(), "rho_s_kg_per_m3", w);
    ds.inputs.L_m = h5::ReadOptionalNumberAttr(g.get(), "L_m", w);
    ds.inputs.width_m = h5::ReadOptionalNumberAttr(g.get(), "width_m", w);
    ds.inputs.D_m = h5::ReadOptionalNumberAttr(g.get(), "D_m", w);
  }
  ds.series = ReadSeries(fid, "time_series", path);
  if (h5::Exists(fid, "raw_time_series")) ds.raw_series = ReadSeries(fid, "raw_time_series", path);
  if (h5::Exists(fid, "deposit")) {
    h5::Handle g = h5::OpenGroup(fid, "deposit", root);
    const h5::Where w{path, "/deposit"};
    ds.deposit = DepositProfile{h5::ReadArray(g.get(), "x_m", w).values,
                                h5::ReadArray(g.get(), "z_m", w).values};
  }
  if (h5::Exists(fid, "initial_packing")) ds.packing = ReadParticles(fid, "initial_packing", path);
  if (h5::Exists(fid, "final_state")) ds.final_state = ReadParticles(fid, "final_state", path);
  {
    h5::Handle g = h5::OpenGroup(fid, "provenance", root);
    const h5::Where w{path, "/provenance"};
    for (const std::string& name : h5::ChildNames(g.get(), w)) {
      h5::Handle step = h5::OpenGroup(g.get(), name, w);
      const h5::Where sw{path, "/provenance/" + name};
      ProvenanceStep s;
      s.step = h5::ReadStringAttr(step.get(), "step", sw);
      h5::Handle params = h5::OpenGroup(step.get(), "parameters", sw);
      s.parameters = ReadAttrs(params.get(), {path, sw.path + "/parameters"});
      ds.provenance.push_back(std::move(s));
    }
  }
  if (const Violations bad = ds.Validate(); !bad.empty()) Reject(path, "invalid dataset: " + bad.Joined());
  return ds;
}

}  // namespace impactfit::data
