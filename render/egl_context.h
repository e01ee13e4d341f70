#pragma once

#include <memory>
#include <stdexcept>
#include <string>

namespace gd::render {

// Rendering could not start or a frame could not be made (no EGL platform,
// no GL context, an off-screen buffer too small). A trial records it as a
// warning; it never ends a run.
class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class EglPlatform {
  kDevice,       // EGL_EXT_platform_device: a GPU, no display server needed
  kSurfaceless,  // EGL_MESA_platform_surfaceless: Mesa (llvmpipe without a GPU)
};

const char* ToString(EglPlatform platform);

// An off-screen desktop-OpenGL (compatibility profile, which MuJoCo's mjr
// needs) context without a window or pbuffer: MuJoCo renders into its own
// framebuffer objects.
//
// The platform is chosen, in order: `GD_EGL_PLATFORM` (`device` or
// `surfaceless`) when set, else the device platform on a hardware device
// (Mesa's software device is skipped there so that its llvmpipe is reached
// through the surfaceless platform, the path measured in
// shared/reference/build.md), else surfaceless. Extension entry points come
// from eglGetProcAddress, so nothing but libEGL is linked.
class EglContext {
 public:
  // Creates a context (not yet current). Throws RenderError naming every
  // platform tried and why each failed.
  static std::unique_ptr<EglContext> Create();
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  // Binds the context to the calling thread. A context is current on at most
  // one thread at a time (EGL's rule), so each thread needs its own.
  void MakeCurrent();
  void ReleaseCurrent();

  EglPlatform platform() const { return platform_; }
  // "surfaceless: llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 (Compatibility Profile) Mesa 22.3.6"
  // (GL strings read once the context was first made current).
  const std::string& description() const { return description_; }

 private:
  EglContext() = default;
  void* display_ = nullptr;  // EGLDisplay
  void* context_ = nullptr;  // EGLContext
  EglPlatform platform_ = EglPlatform::kSurfaceless;
  std::string description_;
};

// This thread's context, created on first use and current on this thread
// until the thread ends (see render/mujoco_renderer.h for why one per thread).
// Throws RenderError when no context can be created; a later call retries.
EglContext& ThreadEglContext();

}  // namespace gd::render
