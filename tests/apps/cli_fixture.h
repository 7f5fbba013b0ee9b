// Runs the `impactfit` binary in a fresh temporary folder per test
// (support/temp_dir.h: removed after the test unless IMPACTFIT_KEEP_TEST_DIRS).
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "support/temp_dir.h"

namespace impactfit::testing_cli {
namespace fs = std::filesystem;

struct Result {
  int code = -1;
  std::string out, err;
};

class CliFixture : public test_support::TempDirTest {
 protected:

  Result Run(const std::string& args) {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd = std::string(IMPACTFIT_BIN) + " " + args + " >" + out.string() +
                            " 2>" + err.string() + " </dev/null";
    const int status = std::system(cmd.c_str());
    Result r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = Slurp(out);
    r.err = Slurp(err);
    fs::remove(out);
    fs::remove(err);
    return r;
  }
  static std::string Slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  // Files in the folder other than the captured streams.
  std::size_t FileCount() const {
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(dir_)) {
      const auto name = e.path().filename().string();
      if (name != "stdout.txt" && name != "stderr.txt") ++n;
    }
    return n;
  }
};

}  // namespace impactfit::testing_cli
