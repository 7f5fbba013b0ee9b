#include "impactfit/data/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <system_error>

#include "impactfit/core/error.h"

namespace impactfit::data {
namespace fs = std::filesystem;

namespace {
std::atomic<unsigned> g_counter{0};
}

AtomicFile::AtomicFile(fs::path destination) : destination_(std::move(destination)) {
  const fs::path dir = destination_.has_parent_path() ? destination_.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError("cannot write " + destination_.string() + ": folder " + dir.string() +
                     " does not exist");
  temp_ = dir / ("." + destination_.filename().string() + ".tmp." + std::to_string(::getpid()) +
                 "." + std::to_string(g_counter++));
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicFile::Commit() {
  std::error_code ec;
  fs::rename(temp_, destination_, ec);
  if (ec) throw std::runtime_error("cannot rename " + temp_.string() + " to " +
                                   destination_.string() + ": " + ec.message());
  committed_ = true;
}

AtomicTextFile::AtomicTextFile(const fs::path& destination)
    : file_(destination), out_(file_.temp_path()) {
  if (!out_) throw InputError("cannot write " + destination.string() + ": cannot create " +
                              file_.temp_path().string());
}

void AtomicTextFile::Commit() {
  out_.flush();
  if (!out_) throw std::runtime_error("error while writing " + file_.destination().string());
  out_.close();
  file_.Commit();
}

}  // namespace impactfit::data

namespace impactfit::data {

void WriteTextFileAtomic(const std::filesystem::path& path, const std::string& content) {
  AtomicTextFile f(path);
  f.stream() << content;
  f.Commit();
}

}  // namespace impactfit::data
