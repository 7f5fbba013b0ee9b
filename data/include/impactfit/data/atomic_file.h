// Atomic output files: everything ImpactFit writes goes to a temporary name
// in the destination folder, is flushed to disk (fsync) and renamed over the
// destination only when complete (then the folder is synced too), so an
// interrupted run never leaves a file that looks finished.
//
// Every writer in data/ goes through AtomicFile; every command checks its
// outputs first with CheckOutputFile/CheckOutputFolder (output_check.h
// semantics below), before any work. A destination that is a symbolic link
// is written through the link: the link's target is replaced, the link
// stays. A destination that exists and is not a regular file (a folder, a
// device, a pipe) is refused.
//
// Temporary names are ".<name>.tmp.<pid>.<n>": a temporary whose process is
// no longer running is stale and is removed by the next writer of the same
// destination (RemoveStaleTemps); a live process's temporary is never
// touched.
#pragma once

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace impactfit::data {

class AtomicFile {
 public:
  // Picks a unique temporary path beside `destination` (after following a
  // symbolic link) and removes the stale temporaries of that destination.
  // Throws InputError if the destination is not a regular file or its
  // folder does not exist.
  explicit AtomicFile(std::filesystem::path destination);
  ~AtomicFile();  // removes the temporary file unless Commit() succeeded
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::filesystem::path& temp_path() const { return temp_; }
  // The path as given (for messages) and the file actually replaced.
  const std::filesystem::path& destination() const { return destination_; }
  const std::filesystem::path& target() const { return target_; }
  // Writes `bytes` to the temporary file, fsyncs it, renames it onto the
  // target and fsyncs the folder; throws std::runtime_error (naming the
  // destination and the system's reason) on failure, removing the
  // temporary file.
  void WriteAndCommit(const void* bytes, std::size_t size);
  // The two halves: Write() (re)writes and fsyncs the temporary file,
  // Commit() renames it onto the target and fsyncs the folder.
  void Write(const void* bytes, std::size_t size);
  void Commit();

 private:
  std::filesystem::path destination_, target_, temp_;
  bool written_ = false, committed_ = false;
};

// A text file written through AtomicFile: the text is kept in memory and
// written in one go by Commit().
class AtomicTextFile {
 public:
  explicit AtomicTextFile(const std::filesystem::path& destination);
  std::ostream& stream() { return out_; }
  void Commit();

 private:
  AtomicFile file_;
  std::ostringstream out_;
};

// Writes `content` to `path` through AtomicTextFile (reports, summaries).
void WriteTextFileAtomic(const std::filesystem::path& path, const std::string& content);

// Removes the stale temporaries of `destination` (".<name>.tmp.<pid>.<n>"
// beside it whose process <pid> is not running); returns how many.
int RemoveStaleTemps(const std::filesystem::path& destination);

// Pre-flight check of an output file named by `option` (e.g. "-o"), before
// any work: throws InputError (one line: the option, the path, why) if the
// path is empty, names an existing folder, device or other non-regular file
// (after following symbolic links), lies in a folder that does not exist, or
// is the same file (device and inode) as one of `inputs`.
void CheckOutputFile(const std::string& option, const std::filesystem::path& path,
                     const std::vector<std::filesystem::path>& inputs = {});

// The same for an output folder (created later if missing): refused if it
// exists and is not a folder, or if its parent does not exist and cannot
// be created.
void CheckOutputFolder(const std::string& option, const std::filesystem::path& path);

// Whether a and b are the same existing file (device and inode).
bool SameFile(const std::filesystem::path& a, const std::filesystem::path& b);

// Files written (committed) by a command that must not outlive its failure
// (e.g. VTK snapshots of a run whose dataset could not be written): removed
// by the destructor unless Keep() was called.
class OutputSet {
 public:
  OutputSet() = default;
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  void Add(const std::filesystem::path& p) { paths_.push_back(p); }
  void Keep() { paths_.clear(); }

 private:
  std::vector<std::filesystem::path> paths_;
};

}  // namespace impactfit::data
