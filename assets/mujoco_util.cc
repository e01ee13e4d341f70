#include "assets/mujoco_util.h"

#include <fmt/format.h>

#include <cstring>
#include <mutex>
#include <regex>
#include <utility>

#include "assets/error.h"

namespace gd::assets {
namespace {

thread_local std::string tls_warnings;

[[noreturn]] void ThrowOnError(const char* message) { throw MujocoError(message); }

void CollectWarning(const char* message) {
  if (!tls_warnings.empty()) tls_warnings += "; ";
  tls_warnings += message;
}

struct VfsDeleter {
  void operator()(mjVFS* vfs) const {
    mj_deleteVFS(vfs);
    delete vfs;
  }
};

// MuJoCo names an element's line as "line N" or "line = N" (2.2.2). At most
// nine digits: a name in the message may hold any text, and stoul must not throw.
std::string WithSourceLines(const std::string& message, const std::vector<int>& source_lines) {
  static const std::regex kLine(R"(line( =)? (\d{1,9}))");
  std::string out;
  auto last = message.cbegin();
  for (std::sregex_iterator it(message.begin(), message.end(), kLine), end; it != end; ++it) {
    const size_t line = std::stoul((*it)[2].str());
    out.append(last, (*it)[0].first);
    out += line >= 1 && line <= source_lines.size() && source_lines[line - 1] > 0
               ? fmt::format("line {}", source_lines[line - 1])
               : it->str();
    last = (*it)[0].second;
  }
  return out.append(last, message.cend());
}

}  // namespace

void InstallMujocoHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = ThrowOnError;
    mju_user_warning = CollectWarning;
  });
}

std::string TakeMujocoWarnings() { return std::exchange(tls_warnings, std::string()); }

ModelPtr CompileMjcf(const std::string& xml, const std::map<std::string, std::string>& files,
                     const std::string& source, const std::vector<int>& source_lines) {
  InstallMujocoHandlers();
  // mjVFS is about 2 MB in 2.2.2: never on the stack.
  std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS);
  mj_defaultVFS(vfs.get());
  auto add = [&](const std::string& name, const std::string& bytes) {
    if (mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(bytes.size())) != 0) {
      throw InputError(
          fmt::format("{}: cannot add '{}' to MuJoCo's virtual file system "
                      "(full, or a duplicate name)",
                      source, name));
    }
    const int index = mj_findFileVFS(vfs.get(), name.c_str());
    std::memcpy(vfs->filedata[index], bytes.data(), bytes.size());
  };
  for (const auto& [name, bytes] : files) add(name, bytes);
  const std::string scene_name = "gd_model.xml";
  add(scene_name, xml);

  char error[1024] = "";
  mjModel* model = nullptr;
  try {
    model = mj_loadXML(scene_name.c_str(), vfs.get(), error, sizeof(error));
  } catch (const MujocoError& e) {
    throw InputError(fmt::format("{}: MuJoCo could not compile the model: {}", source,
                                 WithSourceLines(e.what(), source_lines)));
  }
  if (model == nullptr) {
    throw InputError(fmt::format("{}: MuJoCo could not compile the model: {}", source,
                                 WithSourceLines(error, source_lines)));
  }
  return ModelPtr(model);
}

int BodyId(const mjModel* m, const std::string& name) {
  return mj_name2id(m, mjOBJ_BODY, name.c_str());
}
int JointId(const mjModel* m, const std::string& name) {
  return mj_name2id(m, mjOBJ_JOINT, name.c_str());
}
int SiteId(const mjModel* m, const std::string& name) {
  return mj_name2id(m, mjOBJ_SITE, name.c_str());
}

}  // namespace gd::assets
