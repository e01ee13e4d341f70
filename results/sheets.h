#pragma once

// Sheets for what the harness cannot run: real-robot grasps (the seed
// paper's Table III: objects × trials) and manipulation (Table IV: tasks ×
// stages generation, grasp, manipulation). `gdbench sheet make` writes a CSV
// template, people fill it in at the robot, `gdbench sheet ingest` checks it
// and prints the table (docs/sheets.md).
//
//   grasp:        object,method,trial,success,notes
//   manipulation: task,object,method,trial,generation,grasp,manipulation,notes
//
// Outcomes are 1 (succeeded) or 0 (failed); a stage after a failed one is
// left empty (it did not happen). notes is free text.

#include <filesystem>
#include <string>
#include <vector>

#include "results/tables.h"

namespace gd::results {

enum class SheetKind { kGrasp, kManipulation };

struct SheetRequest {
  SheetKind kind = SheetKind::kGrasp;
  std::vector<std::string> methods;
  // grasp: object names; manipulation: "task:object" pairs.
  std::vector<std::string> items;
  int trials = 10;  // per (item, method)
};

// The template's text: a header and one row per (item, method, trial), the
// outcomes empty. Throws ResultsError for no methods, no items, trials < 1,
// or a name with a comma, quote or line break.
std::string MakeSheet(const SheetRequest& request);

struct SheetRow {
  int line = 0;
  std::string task, object, method;
  int trial = 0;
  // grasp: {success}; manipulation: {generation, grasp, manipulation};
  // -1 where the stage did not happen.
  std::vector<int> outcomes;
};

struct Sheet {
  SheetKind kind = SheetKind::kGrasp;
  std::vector<SheetRow> rows;
};

// Reads a filled sheet. Throws ResultsError "<file>: line <n>: column
// '<name>': expected ..., found '...'" for a header of neither kind, a row
// with too few or too many fields, an outcome other than 0, 1 or empty, an
// empty first stage, a stage after a failure filled in or after a success
// left empty, a trial that is not a positive integer, or the same (task,
// object, method, trial) twice.
Sheet ReadSheet(const std::filesystem::path& path);

// Table III (grasp): methods down, objects across with their successes of
// trials ("7/10"), then the mean success rate in %. Table IV
// (manipulation): methods down, per (task, object) the rate of trials that
// got through each stage, in %, cumulative (a grasp counts only after a
// generation). md or tex (booktabs).
std::string FormatSheetTable(const Sheet& sheet, TableFormat format);

}  // namespace gd::results
