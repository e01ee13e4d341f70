#include "assets/mujoco_util.h"

#include <fmt/format.h>

#include <cstring>
#include <mutex>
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
                     const std::string& source) {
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
    throw InputError(fmt::format("{}: MuJoCo could not compile the model: {}", source, e.what()));
  }
  if (model == nullptr) {
    throw InputError(fmt::format("{}: MuJoCo could not compile the model: {}", source, error));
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
