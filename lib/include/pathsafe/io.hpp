#pragma once
// File formats (docs/conventions.md, "Files"): robot files and scenario files (JSON). Validation happens here,
// at the edge: every field is checked (presence, type, size, NaN/Inf, sign, range) and a
// failure throws InputError whose message names the file and the field, e.g.
//   data/scenarios/bad.json: obstacles[1].capsule.radius: must be ≥ 0 (got -0.1)
// The field is a JSON path ("q_deg[3]", "robot.joints[2].braking_time"; "file" when the file
// cannot be read, "JSON" for a syntax error, with the parser's byte position). Keys named
// source, notes, assumptions, description or starting with '_' are documentation and are
// ignored; any other unknown key, a repeated key, or a number that overflows a double
// (1e999) is an error.

#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "pathsafe/robot.hpp"
#include "pathsafe/scenario.hpp"

namespace pathsafe {

/// `text` as one line of a message: each control byte (a newline or CR inside a file name, a
/// JSON key or a CSV cell) as \xNN, so that bad input is always reported on one line.
std::string one_line(std::string_view text);

class InputError : public std::runtime_error {
 public:
  /// An empty `field` (an empty JSON key) is named "".
  InputError(std::string file, std::string field, const std::string& what)
      : InputError(Named{std::move(file), field.empty() ? std::string("\"\"") : std::move(field)}, what) {}
  const std::string& file() const noexcept { return file_; }
  const std::string& field() const noexcept { return field_; }

 private:
  struct Named {
    std::string file, field;
  };
  InputError(Named n, const std::string& what)
      : std::runtime_error(one_line(n.file + ": " + n.field + ": " + what)), file_(std::move(n.file)), field_(std::move(n.field)) {}

  std::string file_;
  std::string field_;
};

/// Reads a robot file (docs/conventions.md). Angles in the file are degrees; the Robot holds radians.
Robot load_robot(const std::string& path);

/// Parses robot JSON text; `source` names it in messages (a file's text without the file, or
/// the Python module's dicts).
Robot parse_robot(const std::string& text, const std::string& source);

/// Reads a scenario file; its "robot" is a path relative to the scenario file, or inline.
Scenario load_scenario(const std::string& path);

/// Parses scenario JSON text; `source` names it in messages and anchors relative paths
/// (its directory is used to resolve a robot path).
Scenario parse_scenario(const std::string& text, const std::string& source);

/// The whole file as text; InputError (field "file") when it cannot be read or is a directory.
std::string read_text_file(const std::string& path);

/// The strict JSON check every reader of this library applies, for readers of other JSON
/// formats that parse the text themselves: a syntax error, a repeated key at any depth, or a
/// number that overflows a double throws InputError naming `source` and the JSON path.
void check_json(const std::string& text, const std::string& source);

/// Whether `key` is documentation (source, notes, assumptions, description, or `_…`), which
/// every reader ignores.
bool is_documentary_key(std::string_view key) noexcept;

/// The scenario as a self-contained JSON document (robot inline) that parse_scenario reads
/// back to the same values: any input can be printed as a regression test.
std::string scenario_to_json(const Scenario& scenario);

}  // namespace pathsafe
