// Filled real-robot and manipulation sheets (CSV), then their table.
#include "fuzz/fuzz_support.h"
#include "results/error.h"
#include "results/sheets.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = gd::fuzz::WriteInput("sheet.csv", data, size);
  gd::fuzz::Expecting<gd::results::ResultsError>([&] {
    const gd::results::Sheet sheet = gd::results::ReadSheet(path);
    gd::results::FormatSheetTable(sheet, gd::results::TableFormat::kLatex);
  });
  return 0;
}
