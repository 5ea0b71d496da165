#pragma once
// The contract of a reader's error (io.hpp): it names a file and a field, and its message is
// one line, so the command line's "exit 2 with one line on stderr" holds for every input.

#include <string>

#include "pathsafe/io.hpp"
#include "support/fuzz_input.hpp"

namespace pathsafe::fuzz {

/// Aborts unless `e` names a file (`expected_file`, when given) and a field on one line.
inline void check_input_error(const InputError& e, const std::string& expected_file = {}) {
  if (e.file().empty() || e.field().empty()) fail("InputError without a file or a field");
  if (!expected_file.empty() && e.file() != expected_file) fail("InputError names another file");
  const std::string what = e.what();
  if (what.find('\n') != std::string::npos || what.find('\r') != std::string::npos) fail("InputError message is not one line");
}

}  // namespace pathsafe::fuzz
