// `pathsafe`: the command line (README, Command line). Subcommand dispatch and the one place where
// errors become exit codes (common.hpp): nothing escapes main, every failure is one line
// on stderr.

#include <exception>
#include <functional>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "common.hpp"
#include "pathsafe/config.hpp"
#include "pathsafe/io.hpp"
#include "registry.hpp"

namespace {

int fail(int code, const std::string& message) {
  std::cerr << "pathsafe: " << pathsafe::cli::one_line(message) << '\n';
  return code;
}

int run(int argc, char** argv) {
  using namespace pathsafe::cli;
  CLI::App app{"pathsafe — path-consistent safety velocity scaling (Zanchettin & Rocco, IROS 2013)", "pathsafe"};
  // Computed only when asked for: listing the pairs instantiates every backend.
  app.set_version_flag("--version", std::function<std::string()>([] {
                         return std::string("pathsafe ") + PATHSAFE_VERSION_STRING +
                                "\nformulation/solver pairs: " + describe_pairs();
                       }));
  app.require_subcommand(1);
  app.footer(
      "Exit codes: 0 a result was printed (a stop included); 1 internal error; 2 bad input, bad option,\n"
      "unknown name, pair not in this build, unsupported capsule rule, usage error (one line on stderr).\n");

  EvalOptions eval;
  CLI::App* eval_cmd = add_eval_command(app, eval);
  RegionOptions region;
  CLI::App* region_cmd = add_region_command(app, region);
  StudyOptions study;
  CLI::App* study_cmd = add_study_command(app, study);
  CompareOptions compare;
  CLI::App* compare_cmd = add_compare_command(app, compare);
  CaseStudyOptions case_study;
  CLI::App* case_study_cmd = add_case_study_command(app, case_study);
  ServeOptions serve;
  CLI::App* serve_cmd = add_serve_command(app, serve);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);  // --help, --version
    return fail(kExitBadInput, std::string(e.what()) + " (see pathsafe --help)");
  }
  if (eval_cmd->parsed()) return run_eval(eval);
  if (region_cmd->parsed()) return run_region(region);
  if (study_cmd->parsed()) return run_study(study);
  if (compare_cmd->parsed()) return run_compare(compare);
  if (case_study_cmd->parsed()) return run_case_study(case_study);
  if (serve_cmd->parsed()) return run_serve(serve);
  return fail(kExitBadInput, "no subcommand given (see pathsafe --help)");
}

}  // namespace

int main(int argc, char** argv) {
  using pathsafe::cli::kExitBadInput;
  using pathsafe::cli::kExitInternal;
  try {
    return run(argc, argv);
  } catch (const pathsafe::InputError& e) {
    return fail(kExitBadInput, e.what());
  } catch (const pathsafe::cli::UsageError& e) {
    return fail(kExitBadInput, e.what());
  } catch (const std::exception& e) {
    return fail(kExitInternal, std::string("internal error: ") + e.what());
  } catch (...) {
    return fail(kExitInternal, "internal error: unknown exception");
  }
}
