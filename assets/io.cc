#include "assets/io.h"

#include <fmt/format.h>

#include <fstream>
#include <sstream>

#include "assets/error.h"

namespace gd::assets {

std::string ReadFileBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot read", path.string()));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace gd::assets
