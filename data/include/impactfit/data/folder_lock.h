// An advisory lock on an output folder (a campaign's or a recalibration's),
// so that two commands never write into one folder at once: flock() on
// DIR/.lock, which also holds "pid <pid> host <host>" of its owner. The
// kernel drops a flock when its process dies, so a lock file left by a
// killed run is stale and is simply taken over. Released (and the file
// removed) by the destructor.
#pragma once

#include <filesystem>
#include <string>

namespace impactfit::data {

class FolderLock {
 public:
  // Creates `dir` if missing and locks it; throws InputError naming the
  // holder ("pid 123 on host h") if another process holds the lock.
  // `option` names the folder's option in the message (e.g. "-o").
  FolderLock(const std::filesystem::path& dir, const std::string& option);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  // The previous owner when the lock file was stale ("" otherwise).
  const std::string& stale_owner() const { return stale_owner_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  std::string stale_owner_;
};

}  // namespace impactfit::data
