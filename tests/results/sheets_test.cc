#include "results/sheets.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "results/error.h"
#include "tests/support/test_support.h"

namespace {

using gd::results::FormatSheetTable;
using gd::results::MakeSheet;
using gd::results::ReadSheet;
using gd::results::SheetKind;
using gd::results::TableFormat;
using ::testing::HasSubstr;

std::string ErrorOf(const std::string& text) {
  gd::testing::ScratchDir dir("sheet-bad");
  gd::testing::WriteFile(dir.path() / "s.csv", text);
  try {
    ReadSheet(dir.path() / "s.csv");
  } catch (const gd::results::ResultsError& e) {
    return e.what();
  }
  return "";
}

TEST(Sheets, AGraspTemplateFilledInBecomesTableThree) {
  gd::results::SheetRequest request;
  request.methods = {"graspdreamer", "graspgpt"};
  request.items = {"mug", "knife"};
  request.trials = 2;
  const std::string text = MakeSheet(request);
  EXPECT_THAT(text, HasSubstr("object,method,trial,success,notes\nmug,graspdreamer,1,,\n"));
  // Fill it: graspdreamer holds the mug twice and the knife once; graspgpt once in all.
  std::string filled = text;
  for (const auto& [row, value] :
       std::vector<std::pair<std::string, std::string>>{{"mug,graspdreamer,1,", "1"},
                                                        {"mug,graspdreamer,2,", "1"},
                                                        {"knife,graspdreamer,1,", "0"},
                                                        {"knife,graspdreamer,2,", "1"},
                                                        {"mug,graspgpt,1,", "0"},
                                                        {"mug,graspgpt,2,", "1"},
                                                        {"knife,graspgpt,1,", "0"},
                                                        {"knife,graspgpt,2,", "0"}}) {
    filled.replace(filled.find(row + ","), row.size() + 1, row + value + ",");
  }
  filled.replace(filled.find("knife,graspgpt,2,0,"), 19,
                 "knife,graspgpt,2,0,\"slipped, then fell\"");
  gd::testing::ScratchDir dir("sheet");
  gd::testing::WriteFile(dir.path() / "s.csv", filled);
  const gd::results::Sheet sheet = ReadSheet(dir.path() / "s.csv");
  EXPECT_EQ(sheet.kind, SheetKind::kGrasp);
  ASSERT_EQ(sheet.rows.size(), 8u);
  const std::string table = FormatSheetTable(sheet, TableFormat::kMarkdown);
  EXPECT_THAT(table, HasSubstr("| Method | mug | knife | Success (%) |"));
  EXPECT_THAT(table, HasSubstr("| graspdreamer | 2/2 | 1/2 | 75.0 |"));
  EXPECT_THAT(table, HasSubstr("| graspgpt | 1/2 | 0/2 | 25.0 |"));
  EXPECT_THAT(FormatSheetTable(sheet, TableFormat::kLatex),
              HasSubstr("graspdreamer & 2/2 & 1/2 & 75.0 \\\\"));
}

TEST(Sheets, ManipulationStagesCountOnlyTrialsThatGotThatFar) {
  const std::string sheet_text =
      "task,object,method,trial,generation,grasp,manipulation,notes\n"
      "pour,mug,graspdreamer,1,1,1,1,\n"
      "pour,mug,graspdreamer,2,1,1,0,spilled\n"
      "pour,mug,graspdreamer,3,1,0,,\n"
      "pour,mug,graspdreamer,4,0,,,no video\n";
  gd::testing::ScratchDir dir("sheet-manip");
  gd::testing::WriteFile(dir.path() / "m.csv", sheet_text);
  const std::string table =
      FormatSheetTable(ReadSheet(dir.path() / "m.csv"), TableFormat::kMarkdown);
  EXPECT_THAT(table, HasSubstr("| Method | Generation (pour (mug)) | Grasp (pour (mug)) | "
                               "Manipulation (pour (mug)) |"));
  EXPECT_THAT(table, HasSubstr("| graspdreamer | 75.0 | 50.0 | 25.0 |"));
  EXPECT_THAT(FormatSheetTable(ReadSheet(dir.path() / "m.csv"), TableFormat::kLatex),
              HasSubstr("\\multicolumn{3}{c}{pour (mug)}"));
}

TEST(Sheets, ABadCellIsRefusedNamingTheLineAndColumn) {
  const std::string grasp = "object,method,trial,success,notes\n";
  EXPECT_THAT(
      ErrorOf(grasp + "mug,a,1,yes,\n"),
      HasSubstr(
          "s.csv: line 2: column 'success': expected 1 (succeeded) or 0 (failed), found 'yes'"));
  EXPECT_THAT(ErrorOf(grasp + "mug,a,1,1,\nmug,a,1,0,\n"),
              HasSubstr("line 3: trial 1 of a on mug appears twice"));
  EXPECT_THAT(ErrorOf(grasp + "mug,a,0,1,\n"),
              HasSubstr("line 2: column 'trial': expected a trial number from 1"));
  EXPECT_THAT(ErrorOf(grasp + "mug,a,1,1\n"), HasSubstr("line 2: expected 5 fields"));
  EXPECT_THAT(ErrorOf("object,method,try,success,notes\n"),
              HasSubstr("line 1: expected the header"));
  const std::string manipulation = "task,object,method,trial,generation,grasp,manipulation,notes\n";
  EXPECT_THAT(ErrorOf(manipulation + "pour,mug,a,1,0,1,,\n"),
              HasSubstr("line 2: column 'grasp': expected empty: an earlier stage failed"));
  EXPECT_THAT(ErrorOf(manipulation + "pour,mug,a,1,1,,,\n"),
              HasSubstr("line 2: column 'grasp': expected 1 or 0 (the stage before succeeded"));
  EXPECT_THAT(ErrorOf(grasp), HasSubstr("no filled row"));
}

}  // namespace
