#pragma once

#include <mujoco/mujoco.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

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
// lower case. Throws gd::InputError with MuJoCo's message, prefixed by `source`;
// the message's "line N" becomes source_lines[N - 1] where that is known (> 0).
ModelPtr CompileMjcf(const std::string& xml, const std::map<std::string, std::string>& files,
                     const std::string& source, const std::vector<int>& source_lines = {});

// Ids by name; -1 when absent.
int BodyId(const mjModel* m, const std::string& name);
int JointId(const mjModel* m, const std::string& name);
int SiteId(const mjModel* m, const std::string& name);

}  // namespace gd::assets
