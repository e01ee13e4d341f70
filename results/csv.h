#pragma once

#include <string>
#include <vector>

namespace gd::results {

// The fields of one CSV line (RFC 4180 quoting, "" for a quote inside quotes),
// each trimmed of surrounding spaces and tabs.
std::vector<std::string> SplitCsvLine(const std::string& line);

}  // namespace gd::results
