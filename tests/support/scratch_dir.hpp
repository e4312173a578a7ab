#pragma once
/// Scratch directories for tests that write campaigns, traces or reports to disk.
///
/// `scratch_dir("name")` is `<temp>/swarmform-test-<pid>-name`, emptied before it is returned:
/// unique per process, because CTest runs every test as its own process (`-j`) and two suites
/// (Release, sanitizers) may run at once. Every directory handed out is removed after the
/// process's last test when all of its tests passed; after a failure they stay, and their paths
/// are printed, for inspection. Without this each `ctest` run left 17 directories in /tmp.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <string>
#include <system_error>
#include <vector>

namespace swarmform::testing {

class ScratchDirs : public ::testing::Environment {
 public:
  static std::vector<std::filesystem::path>& handed_out() {
    static std::vector<std::filesystem::path> dirs;
    return dirs;
  }
  void TearDown() override {
    const bool passed = ::testing::UnitTest::GetInstance()->Passed();
    for (const auto& d : handed_out()) {
      if (passed) {
        std::error_code ec;  // best effort: a directory a test already removed is fine
        std::filesystem::remove_all(d, ec);
      } else if (std::filesystem::exists(d)) {
        std::cerr << "scratch directory kept for inspection: " << d.string() << '\n';
      }
    }
    handed_out().clear();
  }
};

// Registered once per test binary, before main runs the tests (gtest's documented way to
// install a global environment from a header).
inline ::testing::Environment* const kScratchDirs =
    ::testing::AddGlobalTestEnvironment(new ScratchDirs);

/// `<temp>/swarmform-test-<pid>-<name>`, removed first if it exists; not created.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() /
                                  ("swarmform-test-" + std::to_string(getpid()) + "-" + name);
  std::filesystem::remove_all(d);
  ScratchDirs::handed_out().push_back(d);
  return d;
}

}  // namespace swarmform::testing
