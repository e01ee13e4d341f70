#pragma once

#include <mujoco/mujoco.h>

#include <map>
#include <memory>
#include <string>

namespace gd::assets {

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// Thrown by MuJoCo's error callback: MuJoCo's default handler exits the process.
class MujocoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Installs process-wide MuJoCo error and warning handlers: errors throw
// MujocoError (recoverable across MuJoCo's C frames; discard the mjData
// afterwards), warnings go to a thread-local buffer instead of stdout and
// MUJOCO_LOG.TXT. Idempotent and thread-safe.
void InstallMujocoHandlers();

// The MuJoCo warnings raised on this thread since the last call, then cleared.
std::string TakeMujocoWarnings();

// Compiles an MJCF document from memory. `files` holds every file the document
// refers to (meshes, textures), keyed by the name used in the document; MuJoCo
// 2.2.2 looks them up path-stripped and lower-cased, so keys must be unique in
// lower case. Throws gd::InputError with MuJoCo's message, prefixed by `source`.
ModelPtr CompileMjcf(const std::string& xml, const std::map<std::string, std::string>& files,
                     const std::string& source);

// Ids by name; -1 when absent.
int BodyId(const mjModel* m, const std::string& name);
int JointId(const mjModel* m, const std::string& name);
int SiteId(const mjModel* m, const std::string& name);

}  // namespace gd::assets
