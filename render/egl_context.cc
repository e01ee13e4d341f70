#include "render/egl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <fmt/format.h>

#include <cstdlib>
#include <cstring>
#include <mutex>
#include <vector>

namespace gd::render {
namespace {

// GL enums and the one GL call made here, without linking libGL/libOpenGL:
// MuJoCo loads its own GL entry points through glad.
constexpr unsigned kGlVendor = 0x1F00, kGlRenderer = 0x1F01, kGlVersion = 0x1F02;
using GlGetString = const unsigned char* (*)(unsigned);

bool HasExtension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  }
  return false;
}

std::string EglErrorName(EGLint error) {
  switch (error) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    default:
      return fmt::format("0x{:04x}", error);
  }
}

// A display initialised once per process and never terminated: eglTerminate
// would pull it from under every other thread's context.
struct Candidate {
  EGLDisplay display = EGL_NO_DISPLAY;
  EglPlatform platform;
  std::string name;  // for messages: "device 0", "surfaceless"
};

// Config and context on an initialised display; empty string on success,
// else why not.
std::string TryContext(EGLDisplay display, EGLContext* context) {
  const EGLint config_attributes[] = {EGL_SURFACE_TYPE,
                                      EGL_PBUFFER_BIT,
                                      EGL_RENDERABLE_TYPE,
                                      EGL_OPENGL_BIT,
                                      EGL_RED_SIZE,
                                      8,
                                      EGL_GREEN_SIZE,
                                      8,
                                      EGL_BLUE_SIZE,
                                      8,
                                      EGL_DEPTH_SIZE,
                                      24,
                                      EGL_NONE};
  EGLConfig config;
  EGLint count = 0;
  if (!eglChooseConfig(display, config_attributes, &config, 1, &count) || count < 1) {
    return fmt::format("no config with desktop OpenGL, pbuffer, RGB8, depth 24 ({})",
                       EglErrorName(eglGetError()));
  }
  if (!eglBindAPI(EGL_OPENGL_API))
    return fmt::format("eglBindAPI(EGL_OPENGL_API) failed ({})", EglErrorName(eglGetError()));
  // No profile attributes: the default is the compatibility profile MuJoCo needs.
  *context = eglCreateContext(display, config, EGL_NO_CONTEXT, nullptr);
  if (*context == EGL_NO_CONTEXT)
    return fmt::format("eglCreateContext failed ({})", EglErrorName(eglGetError()));
  return "";
}

std::string Initialise(EGLDisplay display) {
  EGLint major = 0, minor = 0;
  if (display == EGL_NO_DISPLAY) return "no display";
  if (!eglInitialize(display, &major, &minor))
    return fmt::format("eglInitialize failed ({})", EglErrorName(eglGetError()));
  return "";
}

std::vector<Candidate> DeviceCandidates(const char* client_extensions,
                                        std::vector<std::string>& tried) {
  std::vector<Candidate> out;
  if (!HasExtension(client_extensions, "EGL_EXT_platform_device") ||
      !HasExtension(client_extensions, "EGL_EXT_device_enumeration")) {
    tried.push_back(
        "device: the EGL client lacks EGL_EXT_platform_device or EGL_EXT_device_enumeration");
    return out;
  }
  auto query_devices =
      reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto query_device_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
      eglGetProcAddress("eglQueryDeviceStringEXT"));
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!query_devices || !get_platform_display) {
    tried.push_back("device: eglQueryDevicesEXT or eglGetPlatformDisplayEXT not found");
    return out;
  }
  EGLDeviceEXT devices[16];
  EGLint n = 0;
  if (!query_devices(16, devices, &n) || n == 0) {
    tried.push_back("device: no EGL devices");
    return out;
  }
  for (EGLint i = 0; i < n; ++i) {
    const char* extensions =
        query_device_string ? query_device_string(devices[i], EGL_EXTENSIONS) : nullptr;
    if (HasExtension(extensions, "EGL_MESA_device_software")) {
      tried.push_back(fmt::format("device {}: Mesa's software device, left to surfaceless", i));
      continue;
    }
    out.push_back({get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr),
                   EglPlatform::kDevice, fmt::format("device {}", i)});
  }
  return out;
}

std::vector<Candidate> SurfacelessCandidates(const char* client_extensions,
                                             std::vector<std::string>& tried) {
  if (!HasExtension(client_extensions, "EGL_MESA_platform_surfaceless")) {
    tried.push_back("surfaceless: the EGL client lacks EGL_MESA_platform_surfaceless");
    return {};
  }
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!get_platform_display) {
    tried.push_back("surfaceless: eglGetPlatformDisplayEXT not found");
    return {};
  }
  return {{get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr),
           EglPlatform::kSurfaceless, "surfaceless"}};
}

std::mutex& CreateMutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace

const char* ToString(EglPlatform platform) {
  return platform == EglPlatform::kDevice ? "device" : "surfaceless";
}

std::unique_ptr<EglContext> EglContext::Create() {
  std::lock_guard lock(CreateMutex());
  const char* override_env = std::getenv("GD_EGL_PLATFORM");
  const std::string wanted = override_env ? override_env : "";
  if (!wanted.empty() && wanted != "device" && wanted != "surfaceless") {
    throw RenderError(fmt::format(
        "GD_EGL_PLATFORM: expected 'device' or 'surfaceless' (or unset), found '{}'", wanted));
  }
  // Client extensions (EGL 1.5 / EGL_EXT_client_extensions); null when unsupported.
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  std::vector<std::string> tried;
  std::vector<Candidate> candidates;
  if (wanted != "surfaceless") candidates = DeviceCandidates(client, tried);
  if (wanted != "device") {
    for (Candidate& c : SurfacelessCandidates(client, tried)) candidates.push_back(c);
  }
  for (const Candidate& c : candidates) {
    std::string why = Initialise(c.display);
    EGLContext context = EGL_NO_CONTEXT;
    if (why.empty()) why = TryContext(c.display, &context);
    if (!why.empty()) {
      tried.push_back(c.name + ": " + why);
      continue;
    }
    std::unique_ptr<EglContext> out(new EglContext);
    out->display_ = c.display;
    out->context_ = context;
    out->platform_ = c.platform;
    out->description_ = ToString(c.platform);
    return out;
  }
  std::string message =
      fmt::format("no off-screen OpenGL context through EGL ({}); tried:",
                  wanted.empty() ? "GD_EGL_PLATFORM unset: device, then surfaceless"
                                 : "GD_EGL_PLATFORM=" + wanted);
  for (const std::string& t : tried) message += "\n  " + t;
  throw RenderError(message);
}

EglContext::~EglContext() {
  if (eglGetCurrentContext() == context_) ReleaseCurrent();
  eglDestroyContext(display_, context_);
}

void EglContext::MakeCurrent() {
  // The bound API is per thread; eglMakeCurrent binds for the current one.
  eglBindAPI(EGL_OPENGL_API);
  if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
    throw RenderError(fmt::format("eglMakeCurrent on the {} platform failed ({})",
                                  ToString(platform_), EglErrorName(eglGetError())));
  }
  if (description_.find(':') == std::string::npos) {
    auto get_string = reinterpret_cast<GlGetString>(eglGetProcAddress("glGetString"));
    auto str = [&](unsigned name) {
      const unsigned char* s = get_string ? get_string(name) : nullptr;
      return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
    };
    description_ = fmt::format("{}: {} ({}), OpenGL {}", ToString(platform_), str(kGlRenderer),
                               str(kGlVendor), str(kGlVersion));
  }
}

void EglContext::ReleaseCurrent() {
  eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

EglContext& ThreadEglContext() {
  // Destroyed when the thread ends; eglReleaseThread frees EGL's per-thread state.
  struct Holder {
    std::unique_ptr<EglContext> context;
    ~Holder() {
      context.reset();
      eglReleaseThread();
    }
  };
  thread_local Holder holder;
  if (!holder.context) {
    std::unique_ptr<EglContext> context = EglContext::Create();
    context->MakeCurrent();
    holder.context = std::move(context);
  }
  return *holder.context;
}

}  // namespace gd::render
