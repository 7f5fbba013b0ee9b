#include "impactfit/data/folder_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <system_error>

#include "impactfit/core/error.h"

namespace impactfit::data {
namespace fs = std::filesystem;

namespace {

std::string ReadAll(int fd) {
  std::string s;
  char buf[256];
  ::lseek(fd, 0, SEEK_SET);
  for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;) s.append(buf, static_cast<std::size_t>(n));
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

std::string HostName() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) return "unknown";
  return host;
}

}  // namespace

FolderLock::FolderLock(const fs::path& dir, const std::string& option) : path_(dir / ".lock") {
  const std::string shown = option + " = '" + dir.string() + "'";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec)) throw InputError(shown + ": cannot create the folder");
  // Retry when the file we locked was removed by its releasing owner meanwhile.
  for (int attempt = 0; attempt < 20; ++attempt) {
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
      throw InputError(shown + ": cannot create the lock file " + path_.string() + " (" +
                       std::strerror(errno) + ")");
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      const std::string owner = ReadAll(fd);
      ::close(fd);
      if (err == EWOULDBLOCK)
        throw InputError(shown + ": in use by another command (" +
                         (owner.empty() ? std::string("owner unknown") : owner) + ", lock " +
                         path_.string() + "); wait for it to finish or choose another folder");
      throw InputError(shown + ": cannot lock " + path_.string() + " (" + std::strerror(err) + ")");
    }
    struct stat by_fd{}, by_name{};
    if (::fstat(fd, &by_fd) != 0 || ::stat(path_.c_str(), &by_name) != 0 ||
        by_fd.st_ino != by_name.st_ino || by_fd.st_dev != by_name.st_dev) {
      ::close(fd);  // removed or replaced after we opened it: try again
      continue;
    }
    stale_owner_ = ReadAll(fd);
    const std::string me = "pid " + std::to_string(::getpid()) + " on host " + HostName() + "\n";
    if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, me.data(), me.size(), 0) !=
                                       static_cast<ssize_t>(me.size())) {
      ::close(fd);
      throw InputError(shown + ": cannot write the lock file " + path_.string());
    }
    fd_ = fd;
    return;
  }
  throw InputError(shown + ": cannot lock " + path_.string() + " (it keeps being replaced)");
}

FolderLock::~FolderLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());  // while still locked: a waiting locker then retries on a new file
  ::flock(fd_, LOCK_UN);
  ::close(fd_);
}

}  // namespace impactfit::data
