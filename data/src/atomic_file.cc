#include "impactfit/data/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <system_error>

#include "impactfit/core/error.h"

namespace impactfit::data {
namespace fs = std::filesystem;

namespace {
std::atomic<unsigned> g_counter{0};

// Test hook: IMPACTFIT_FAULT_DISK_FULL_AFTER=N makes every write through
// AtomicFile fail with ENOSPC once the process has written N bytes in all
// (to test the full-disk path without a full disk).
std::atomic<long long> g_written{0};
long long FaultLimit() {
  static const long long limit = [] {
    const char* s = std::getenv("IMPACTFIT_FAULT_DISK_FULL_AFTER");
    if (s == nullptr || *s == '\0') return -1LL;
    char* end = nullptr;
    const long long v = std::strtoll(s, &end, 10);
    return end != nullptr && *end == '\0' && v >= 0 ? v : -1LL;
  }();
  return limit;
}

fs::path FolderOf(const fs::path& p) { return p.has_parent_path() ? p.parent_path() : fs::path("."); }

// Follows symbolic links (at most 40) to the path that will be replaced.
fs::path FollowLinks(fs::path p) {
  std::error_code ec;
  for (int i = 0; i < 40 && fs::is_symlink(p, ec); ++i) {
    const fs::path t = fs::read_symlink(p, ec);
    if (ec) break;
    p = t.is_absolute() ? t : FolderOf(p) / t;
  }
  return p;
}

bool ProcessRunning(long pid) {
  if (pid <= 0) return false;
  if (::kill(static_cast<pid_t>(pid), 0) == 0) return true;
  return errno != ESRCH;  // EPERM: it runs, as another user
}

void SyncFolder(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);  // some file systems refuse to sync a folder; the rename stands
  ::close(fd);
}

std::string Why(int err) { return std::strerror(err); }

}  // namespace

int RemoveStaleTemps(const fs::path& destination) {
  const fs::path target = FollowLinks(destination);
  const std::string prefix = "." + target.filename().string() + ".tmp.";
  std::error_code ec;
  int removed = 0;
  for (const auto& e : fs::directory_iterator(FolderOf(target), ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string rest = name.substr(prefix.size());  // "<pid>.<n>"
    const auto dot = rest.find('.');
    if (dot == std::string::npos || dot == 0) continue;
    char* end = nullptr;
    const long pid = std::strtol(rest.c_str(), &end, 10);
    if (end != rest.c_str() + dot) continue;
    if (pid == static_cast<long>(::getpid()) || ProcessRunning(pid)) continue;
    std::error_code rm;
    if (fs::remove(e.path(), rm)) ++removed;
  }
  return removed;
}

bool SameFile(const fs::path& a, const fs::path& b) {
  struct stat sa{}, sb{};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

void CheckOutputFile(const std::string& option, const fs::path& path,
                     const std::vector<fs::path>& inputs) {
  const std::string shown = option + " = '" + path.string() + "'";
  if (path.empty()) throw InputError(option + ": empty; must name a file to write");
  const fs::path target = FollowLinks(path);
  struct stat st{};
  if (::stat(target.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode))
      throw InputError(shown + ": is a folder; must name a file (e.g. " +
                       (path / "out").string() + ")");
    if (!S_ISREG(st.st_mode))
      throw InputError(shown + ": is not a regular file (a device, pipe or socket); "
                       "must name a regular file");
  }
  std::error_code ec;
  const fs::path dir = FolderOf(target);
  if (!fs::is_directory(dir, ec))
    throw InputError(shown + ": folder " + dir.string() + " does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw InputError(shown + ": folder " + dir.string() + " is not writable");
  for (const fs::path& in : inputs)
    if (SameFile(target, in))
      throw InputError(shown + ": is the input " + in.string() +
                       "; writing it would destroy the input, choose another output");
}

void CheckOutputFolder(const std::string& option, const fs::path& path) {
  const std::string shown = option + " = '" + path.string() + "'";
  if (path.empty()) throw InputError(option + ": empty; must name a folder");
  std::error_code ec;
  if (fs::exists(path, ec) && !fs::is_directory(path, ec))
    throw InputError(shown + ": exists and is not a folder; must name a folder");
}

AtomicFile::AtomicFile(fs::path destination)
    : destination_(std::move(destination)), target_(FollowLinks(destination_)) {
  const fs::path dir = FolderOf(target_);
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError("cannot write " + destination_.string() + ": folder " + dir.string() +
                     " does not exist");
  struct stat st{};
  if (::stat(target_.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    throw InputError("cannot write " + destination_.string() +
                     (S_ISDIR(st.st_mode) ? ": is a folder" : ": is not a regular file"));
  RemoveStaleTemps(target_);
  temp_ = dir / ("." + target_.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
                 std::to_string(g_counter++));
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicFile::WriteAndCommit(const void* bytes, std::size_t size) {
  Write(bytes, size);
  Commit();
}

void AtomicFile::Write(const void* bytes, std::size_t size) {
  if (committed_) throw std::logic_error("AtomicFile written after Commit");
  const std::string what = "cannot write " + destination_.string();
  const int fd = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int err = errno;
    throw std::runtime_error(what + ": cannot create a file in " + FolderOf(target_).string() +
                             " (" + Why(err) + ")");
  }
  const char* p = static_cast<const char*>(bytes);
  std::size_t left = size;
  int err = 0;
  const long long limit = FaultLimit();
  while (left > 0 && err == 0) {
    std::size_t chunk = std::min<std::size_t>(left, std::size_t{1} << 20);
    if (limit >= 0) {
      const long long room = limit - g_written.load();
      if (room <= 0) {
        err = ENOSPC;
        break;
      }
      chunk = std::min<std::size_t>(chunk, static_cast<std::size_t>(room));
    }
    const ssize_t n = ::write(fd, p, chunk);
    if (n < 0) {
      if (errno == EINTR) continue;
      err = errno;
      break;
    }
    g_written += n;
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) {
    std::error_code ec;
    fs::remove(temp_, ec);
    throw std::runtime_error(what + ": " + Why(err));
  }
  written_ = true;
}

void AtomicFile::Commit() {
  if (committed_) throw std::logic_error("AtomicFile committed twice");
  if (!written_) throw std::logic_error("AtomicFile committed before Write");
  const std::string what = "cannot write " + destination_.string();
  int err = 0;
  if (::rename(temp_.c_str(), target_.c_str()) != 0) {
    err = errno;
    std::error_code ec;
    fs::remove(temp_, ec);
    throw std::runtime_error(what + ": cannot replace it (" + Why(err) + ")");
  }
  committed_ = true;
  SyncFolder(FolderOf(target_));
}

AtomicTextFile::AtomicTextFile(const fs::path& destination) : file_(destination) {}

void AtomicTextFile::Commit() {
  if (!out_) throw std::runtime_error("error while writing " + file_.destination().string());
  const std::string text = out_.str();
  file_.WriteAndCommit(text.data(), text.size());
}

void WriteTextFileAtomic(const fs::path& path, const std::string& content) {
  AtomicFile f(path);
  f.WriteAndCommit(content.data(), content.size());
}

OutputSet::~OutputSet() {
  for (const auto& p : paths_) {
    std::error_code ec;
    fs::remove(p, ec);
  }
}

}  // namespace impactfit::data
