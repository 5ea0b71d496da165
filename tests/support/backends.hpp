#pragma once
// The backend table of this build (pathsafe/solvers/registry.hpp) under the tests' names, for
// tests that run the same check over every solver: a backend that was not compiled is
// simply absent, with no stub and no skip inside a test.

#include <string>
#include <vector>

#include "pathsafe/solvers/registry.hpp"

namespace pathsafe::test {

using pathsafe::Backend;
using pathsafe::backends;
using pathsafe::find_backend;
using pathsafe::NormModel;

/// The names of backends(), e.g. for ::testing::ValuesIn.
std::vector<std::string> backend_names();
/// A GoogleTest-safe parameter name ("glpk-simplex" → "glpk_simplex").
std::string backend_test_name(const std::string& name);

}  // namespace pathsafe::test
