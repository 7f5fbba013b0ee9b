// Atomic output files: everything ImpactFit writes goes to a temporary name
// in the destination folder and is renamed over the destination only when
// complete, so an interrupted run never leaves a file that looks finished.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace impactfit::data {

class AtomicFile {
 public:
  // Picks a unique temporary path beside `destination`.
  explicit AtomicFile(std::filesystem::path destination);
  ~AtomicFile();  // removes the temporary file unless Commit() succeeded
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& destination() const { return destination_; }
  // Renames the temporary file onto the destination; throws on failure.
  void Commit();

 private:
  std::filesystem::path destination_;
  std::filesystem::path temp_;
  bool committed_ = false;
};

// A text file written through AtomicFile.
class AtomicTextFile {
 public:
  explicit AtomicTextFile(const std::filesystem::path& destination);
  std::ofstream& stream() { return out_; }
  void Commit();  // flushes, checks the stream, renames

 private:
  AtomicFile file_;
  std::ofstream out_;
};

}  // namespace impactfit::data

namespace impactfit::data {

// Writes `content` to `path` through AtomicTextFile (reports, summaries).
void WriteTextFileAtomic(const std::filesystem::path& path, const std::string& content);

}  // namespace impactfit::data
