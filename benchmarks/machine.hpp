#pragma once
// The machine a measurement ran on (printed with every number, so that a µs figure says where it was measured).

#include <string>

namespace pathsafe::bench {

struct Machine {
  std::string cpu_model;   ///< /proc/cpuinfo "model name" (lscpu's Model name)
  int logical_cpus = 0;    ///< std::thread::hardware_concurrency()
  std::string load_average;  ///< /proc/loadavg's first three fields when the run started
  std::string compiler;    ///< compiler and version
  std::string build_type;  ///< "Release (NDEBUG)" or "assertions on"
};

Machine describe_machine();
/// /proc/loadavg's first three fields now ("" where unavailable).
std::string load_average();

}  // namespace pathsafe::bench
