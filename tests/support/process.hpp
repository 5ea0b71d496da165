#pragma once
// Running the built tools from the tests: the repository root, the `pathsafe` executable, a
// scratch folder per test file and process, and one command run with its exit code, stdout
// and stderr captured. Shared by every test that runs a program (CLI, case study, study,
// references, bridge).

#include <filesystem>
#include <string>
#include <vector>

namespace pathsafe::test {

struct ProcessRun {
  int code = -1;  ///< exit code (−1: killed by a signal)
  std::string out, err;
};

/// The repository root (PATHSAFE_SOURCE_DIR).
std::string source_dir();
/// The pathsafe executable (PATHSAFE_CLI, else $PATHSAFE_CLI), or "" when not built.
std::string cli_path();
/// true when cli_path() names an existing file.
bool cli_built();
/// <PATHSAFE_TEST_TMPDIR or the system temp>/<name>_<pid>, created.
std::filesystem::path scratch_dir(const std::string& name);
/// `s` in single quotes for /bin/sh.
std::string shell_quote(const std::string& s);
/// The whole file (empty when it cannot be read).
std::string slurp(const std::filesystem::path& path);
/// Runs `program args…` from the repository root, `prefix` (e.g. "timeout 20") before it;
/// `program` is passed to the shell as is (quote it), every argument quoted.
ProcessRun run_program(const std::string& program, const std::vector<std::string>& args,
                       const std::string& prefix = "");
/// pathsafe `args…` from the repository root.
ProcessRun run_cli(const std::vector<std::string>& args);

}  // namespace pathsafe::test

/// In a test: skips it when the pathsafe executable was not built (cli_built()).
#define PATHSAFE_REQUIRE_CLI()                                                                  \
  do {                                                                                          \
    if (!::pathsafe::test::cli_built())                                                         \
      GTEST_SKIP() << "pathsafe executable not built (PATHSAFE_CLI not defined)";               \
  } while (0)
