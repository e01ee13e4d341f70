#include "render/mujoco_renderer.h"

#include <EGL/egl.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <thread>

namespace gd::render {
namespace {

constexpr unsigned kGlMultisample = 0x809D;
using GlToggle = void (*)(unsigned);

// MuJoCo's glad keeps GL entry points in process globals that every
// mjr_makeContext reloads (see the header).
std::mutex& GladMutex() {
  static std::mutex mutex;
  return mutex;
}

Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                         const Eigen::Vector3d& image_up) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(image_up).normalized();  // right = forward × up
  const Eigen::Vector3d y = z.cross(x);                      // down
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear().col(0) = x;
  X_WC.linear().col(1) = y;
  X_WC.linear().col(2) = z;
  X_WC.translation() = eye;
  return X_WC;
}

}  // namespace

assets::CameraIntrinsics CenteredIntrinsics(int width, int height, double fovy_deg) {
  assets::CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = 0.5 * height / std::tan(0.5 * fovy_deg * M_PI / 180);
  k.cx = 0.5 * width;
  k.cy = 0.5 * height;
  return k;
}

std::vector<RigCamera> OrbitRig(const Eigen::Vector3d& center_W, double radius_m,
                                const std::vector<std::string>& names,
                                const assets::CameraIntrinsics& intrinsics, double margin) {
  // Half the smaller field of view sets the distance at which the ball fits.
  const double half_fov = std::min(std::atan(0.5 * intrinsics.width / intrinsics.fx),
                                   std::atan(0.5 * intrinsics.height / intrinsics.fy));
  const double distance = radius_m * margin / std::sin(half_fov);
  std::vector<RigCamera> rig;
  for (const std::string& name : names) {
    Eigen::Vector3d direction, up = Eigen::Vector3d::UnitZ();
    if (name == "front") {
      direction = Eigen::Vector3d::UnitX();
    } else if (name == "back") {
      direction = -Eigen::Vector3d::UnitX();
    } else if (name == "left") {
      direction = Eigen::Vector3d::UnitY();
    } else if (name == "right") {
      direction = -Eigen::Vector3d::UnitY();
    } else if (name == "top") {
      direction = Eigen::Vector3d::UnitZ();
      up = -Eigen::Vector3d::UnitX();
    } else if (name == "iso") {
      direction = Eigen::Vector3d(1, 1, 1).normalized();
    } else {
      throw RenderError(
          fmt::format("camera '{}': expected one of front, back, left, right, top, iso", name));
    }
    rig.push_back({name, LookAt(center_W + distance * direction, center_W, up), intrinsics});
  }
  return rig;
}

std::vector<int> GeomLabels(const mjModel* m, int hand_root_body, int object_body,
                            const std::vector<int>& part_geoms) {
  std::vector<int> labels(m->ngeom, kLabelOther);
  for (int g = 0; g < m->ngeom; ++g) {
    int b = m->geom_bodyid[g];
    if (b == object_body) {
      labels[g] = kLabelObject;
      continue;
    }
    while (b > 0 && b != hand_root_body) b = m->body_parentid[b];
    if (hand_root_body >= 0 && b == hand_root_body) labels[g] = kLabelHand;
  }
  for (int g : part_geoms) {
    if (g < 0 || g >= m->ngeom || labels[g] != kLabelObject) {
      throw RenderError(
          fmt::format("task part geom {}: expected a geom of the object body {}", g, object_body));
    }
    labels[g] = kLabelTaskPart;
  }
  return labels;
}

std::vector<int> GeomLabels(const assets::CompiledScene& scene,
                            const std::vector<int>& part_geoms) {
  return GeomLabels(scene.model.get(), scene.layout.hand_root_body, scene.layout.object_body,
                    part_geoms);
}

std::pair<Eigen::Vector3d, double> BoundingBall(const mjModel* m, const mjData* d,
                                                const std::vector<int>& geoms) {
  if (geoms.empty()) throw RenderError("BoundingBall: expected at least one geom, found none");
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (int g : geoms) {
    const Eigen::Vector3d p = Eigen::Map<const Eigen::Vector3d>(d->geom_xpos + 3 * g);
    lo = lo.cwiseMin(p - Eigen::Vector3d::Constant(m->geom_rbound[g]));
    hi = hi.cwiseMax(p + Eigen::Vector3d::Constant(m->geom_rbound[g]));
  }
  const Eigen::Vector3d center = 0.5 * (lo + hi);
  double radius = 0;
  for (int g : geoms) {
    const Eigen::Vector3d p = Eigen::Map<const Eigen::Vector3d>(d->geom_xpos + 3 * g);
    radius = std::max(radius, (p - center).norm() + m->geom_rbound[g]);
  }
  return {center, radius};
}

std::array<bool, mjNGROUP> VisibleGroups(const mjModel* m, const std::vector<int>& geom_labels) {
  std::array<bool, mjNGROUP> groups{true, true, true, false, false, false};
  auto in_range = [&](int g) { return m->geom_group[g] >= 0 && m->geom_group[g] < mjNGROUP; };
  // Per hand body: does it have a geom in groups 0–2?
  std::vector<bool> body_shown(m->nbody, false);
  for (int g = 0; g < m->ngeom; ++g) {
    if (geom_labels[g] == kLabelHand && in_range(g) && m->geom_group[g] <= 2)
      body_shown[m->geom_bodyid[g]] = true;
  }
  for (int g = 0; g < m->ngeom; ++g) {
    if (geom_labels[g] == kLabelHand && in_range(g) && !body_shown[m->geom_bodyid[g]])
      groups[m->geom_group[g]] = true;
  }
  return groups;
}

double MetricDepth(float d, double near_m, double far_m) {
  if (d >= 1.0f) return 0;
  return near_m / (1 - d * (1 - near_m / far_m));
}

struct MujocoRenderer::Impl {
  const mjModel* model = nullptr;
  EglContext* egl = nullptr;
  std::thread::id thread;
  mjvScene scene;
  mjvOption option;
  mjvCamera camera;
  mjrContext context;
  bool have_scene = false, have_context = false;
  GlToggle gl_enable = nullptr, gl_disable = nullptr;
  std::vector<unsigned char> rgb;
  std::vector<float> depth;

  ~Impl() {
    if (have_context) {
      std::lock_guard lock(GladMutex());
      mjr_freeContext(&context);
    }
    if (have_scene) mjv_freeScene(&scene);
  }
};

MujocoRenderer::MujocoRenderer(const mjModel* m, const MujocoRenderOptions& options)
    : impl_(std::make_unique<Impl>()), options_(options) {
  if (options.width <= 0 || options.height <= 0) {
    throw RenderError(fmt::format("render size: expected positive width and height, found {}×{}",
                                  options.width, options.height));
  }
  Impl& I = *impl_;
  I.model = m;
  I.thread = std::this_thread::get_id();
  I.egl = &ThreadEglContext();
  I.egl->MakeCurrent();
  I.gl_enable = reinterpret_cast<GlToggle>(eglGetProcAddress("glEnable"));
  I.gl_disable = reinterpret_cast<GlToggle>(eglGetProcAddress("glDisable"));

  mjv_defaultScene(&I.scene);
  mjv_makeScene(m, &I.scene, 4000);
  I.have_scene = true;
  mjv_defaultOption(&I.option);
  for (int g = 0; g < mjNGROUP; ++g) I.option.geomgroup[g] = options.geom_groups[g];
  mjv_defaultCamera(&I.camera);
  I.scene.flags[mjRND_SHADOW] = options.shadows;
  I.scene.flags[mjRND_REFLECTION] = options.reflections;
  I.scene.flags[mjRND_SKYBOX] = 0;

  // mjr_makeContext sizes the off-screen buffer from the model's visual
  // settings; a shallow copy carries ours without touching the shared,
  // read-only model (mjr only reads the arrays the copy points to).
  auto sized = std::make_unique<mjModel>(*m);
  sized->vis.global.offwidth = std::max(m->vis.global.offwidth, options.width);
  sized->vis.global.offheight = std::max(m->vis.global.offheight, options.height);
  sized->vis.quality.offsamples = std::max(0, options.samples);
  // The shadow map (4096² by default) is most of a context's making when
  // unused; 2.2.2 skips it at size 0.
  if (!options.shadows) sized->vis.quality.shadowsize = 0;
  mjr_defaultContext(&I.context);
  {
    std::lock_guard lock(GladMutex());
    mjr_makeContext(sized.get(), &I.context, mjFONTSCALE_100);
  }
  I.have_context = true;
  mjr_setBuffer(mjFB_OFFSCREEN, &I.context);
  if (I.context.currentBuffer != mjFB_OFFSCREEN) {
    throw RenderError(
        fmt::format("MuJoCo's off-screen buffer is not available ({})", I.egl->description()));
  }
  if (I.context.offWidth < options.width || I.context.offHeight < options.height) {
    throw RenderError(fmt::format("off-screen buffer: expected at least {}×{}, found {}×{}",
                                  options.width, options.height, I.context.offWidth,
                                  I.context.offHeight));
  }
  I.rgb.resize(3 * size_t(options.width) * options.height);
  I.depth.resize(size_t(options.width) * options.height);
}

MujocoRenderer::~MujocoRenderer() = default;

std::string MujocoRenderer::description() const { return impl_->egl->description(); }

namespace {

// Recolours, drops and adds the decor's geoms in a scene mjv_updateScene made.
void AddDecor(const FigureDecor& decor, mjvScene& scene) {
  int kept = 0;
  for (int i = 0; i < scene.ngeom; ++i) {
    mjvGeom& g = scene.geoms[i];
    const bool model_geom = g.objtype == mjOBJ_GEOM && g.objid >= 0;
    if (model_geom && std::find(decor.hidden_geoms.begin(), decor.hidden_geoms.end(), g.objid) !=
                          decor.hidden_geoms.end())
      continue;
    if (model_geom) {
      if (auto it = decor.geom_rgb.find(g.objid); it != decor.geom_rgb.end()) {
        for (int c = 0; c < 3; ++c) g.rgba[c] = static_cast<float>(it->second[c]);
        g.texid = -1;
      }
    }
    scene.geoms[kept++] = g;
  }
  scene.ngeom = kept;
  if (decor.ground_z && scene.ngeom < scene.maxgeom) {
    // A slab rather than a plane: no grid lines, and the same look from
    // below. Its top a little below ground_z: a support plane there (hidden
    // or not) stays in front.
    const double e = decor.ground_half_extent_m, thickness = 0.01 * e;
    const mjtNum size[3] = {e, e, thickness};
    const mjtNum pos[3] = {decor.ground_center_W.x(), decor.ground_center_W.y(),
                           *decor.ground_z - thickness - 0.002 * e};
    const mjtNum identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    const float rgba[4] = {static_cast<float>(decor.ground_rgb[0]),
                           static_cast<float>(decor.ground_rgb[1]),
                           static_cast<float>(decor.ground_rgb[2]), 1};
    mjvGeom& g = scene.geoms[scene.ngeom++];
    mjv_initGeom(&g, mjGEOM_BOX, size, pos, identity, rgba);
    // mjv_initGeom leaves what the slot held before (a hidden geom's ids).
    g.objtype = mjOBJ_UNKNOWN;
    g.objid = -1;
    g.category = mjCAT_DECOR;
    g.emission = 0.3f;
    g.specular = 0;
  }
}

}  // namespace

RaycastImage MujocoRenderer::Render(mjData* d, const RigCamera& camera,
                                    const std::vector<int>* geom_labels,
                                    const std::vector<Tint>& tints, const FigureDecor* decor) {
  Impl& I = *impl_;
  const int W = options_.width, H = options_.height;
  const assets::CameraIntrinsics& k = camera.intrinsics;
  if (std::this_thread::get_id() != I.thread) {
    throw RenderError("MujocoRenderer: used on another thread than the one that made it");
  }
  if (k.width != W || k.height != H || !(k.fx > 0) || std::abs(k.fx - k.fy) > 1e-9 * k.fx) {
    throw RenderError(
        fmt::format("camera '{}': expected {}×{} px with fx == fy > 0, found {}×{} px, fx {} fy {}",
                    camera.name, W, H, k.width, k.height, k.fx, k.fy));
  }
  if (geom_labels != nullptr && static_cast<int>(geom_labels->size()) != I.model->ngeom) {
    throw RenderError(fmt::format("geom labels: expected {} (one per geom), found {}",
                                  I.model->ngeom, geom_labels->size()));
  }
  I.egl->MakeCurrent();
  mjr_setBuffer(mjFB_OFFSCREEN, &I.context);
  mjv_updateScene(I.model, d, &I.option, nullptr, &I.camera, mjCAT_ALL, &I.scene);
  // The scenes have no lights of their own and MuJoCo's default headlight
  // (ambient 0.1, diffuse 0.4) leaves them dim: brighter, for survey sheets.
  for (int i = 0; i < I.scene.nlight; ++i) {
    mjvLight& light = I.scene.lights[i];
    if (!light.headlight) continue;
    for (int c = 0; c < 3; ++c) {
      light.ambient[c] = std::max(light.ambient[c], 0.35f);
      light.diffuse[c] = std::max(light.diffuse[c], 0.65f);
      light.specular[c] = std::min(light.specular[c], 0.2f);
    }
  }

  // Our camera instead of MuJoCo's: the frustum of the pinhole. mjr_render
  // calls glFrustum(center ∓ halfwidth, bottom, top, near, far) with
  // halfwidth = aspect · (top − bottom) / 2, so a point at (x, y, z)_C lands
  // on u = cx + fx·x/z, v = cy + fy·y/z (rows from the top) when, at the near
  // plane n: top − bottom = H·n/fy, (top + bottom)/2 = (cy − H/2)·n/fy and
  // center = (W/2 − cx)·n/fx; fx = fy follows from MuJoCo's aspect rule.
  const double near_m = I.model->vis.map.znear * I.model->stat.extent;
  const double far_m = I.model->vis.map.zfar * I.model->stat.extent;
  const Eigen::Vector3d pos = camera.X_WC.translation();
  const Eigen::Vector3d forward = camera.X_WC.linear().col(2);
  const Eigen::Vector3d up = -camera.X_WC.linear().col(1);
  const double half_height = 0.5 * H * near_m / k.fy;
  const double mid = (k.cy - 0.5 * H) * near_m / k.fy;
  for (mjvGLCamera& c : I.scene.camera) {
    for (int i = 0; i < 3; ++i) {
      c.pos[i] = static_cast<float>(pos[i]);
      c.forward[i] = static_cast<float>(forward[i]);
      c.up[i] = static_cast<float>(up[i]);
    }
    c.frustum_center = static_cast<float>((0.5 * W - k.cx) * near_m / k.fx);
    c.frustum_bottom = static_cast<float>(mid - half_height);
    c.frustum_top = static_cast<float>(mid + half_height);
    c.frustum_near = static_cast<float>(near_m);
    c.frustum_far = static_cast<float>(far_m);
  }
  auto label_of = [&](const mjvGeom& g) {
    if (g.objtype != mjOBJ_GEOM || g.objid < 0) return static_cast<int>(kLabelOther);
    return (*geom_labels)[g.objid];
  };
  if (options_.opaque) {
    for (int i = 0; i < I.scene.ngeom; ++i) I.scene.geoms[i].rgba[3] = 1;
  }
  if (geom_labels != nullptr && !tints.empty()) {
    for (int i = 0; i < I.scene.ngeom; ++i) {
      mjvGeom& g = I.scene.geoms[i];
      for (const Tint& tint : tints) {
        if (label_of(g) != tint.label) continue;
        for (int c = 0; c < 3; ++c) g.rgba[c] = static_cast<float>(tint.rgb[c]);
        g.texid = -1;
      }
    }
  }

  if (decor != nullptr) AddDecor(*decor, I.scene);

  const mjrRect viewport{0, 0, W, H};
  mjr_render(viewport, &I.scene, &I.context);
  mjr_readPixels(I.rgb.data(), I.depth.data(), viewport, &I.context);

  RaycastImage out;
  out.width = W;
  out.height = H;
  out.rgb.resize(3 * size_t(W) * H);
  out.depth.resize(size_t(W) * H);
  out.label.assign(size_t(W) * H, -1);
  // glReadPixels rows run bottom-up; ours top-down.
  for (int v = 0; v < H; ++v) {
    const size_t src = size_t(H - 1 - v) * W, dst = size_t(v) * W;
    std::copy_n(I.rgb.data() + 3 * src, 3 * W, out.rgb.data() + 3 * dst);
    for (int u = 0; u < W; ++u)
      out.depth[dst + u] = static_cast<float>(MetricDepth(I.depth[src + u], near_m, far_m));
  }
  if (decor != nullptr) {
    for (size_t i = 0; i < out.depth.size(); ++i) {
      if (out.depth[i] > 0) continue;
      for (int c = 0; c < 3; ++c)
        out.rgb[3 * i + c] =
            static_cast<uint8_t>(std::lround(255 * std::clamp(decor->background_rgb[c], 0.0, 1.0)));
    }
  }

  if (geom_labels != nullptr && options_.segmentation) {
    // MuJoCo draws segid + 1 as the colour (red = low byte); our segid is the
    // label, so red − 1 is the label and 0 the background. A multisampled
    // edge would blend two codes into a third; on llvmpipe MuJoCo's segment
    // pass shows no blending without our glDisable either (measured), which
    // stays so that no driver's resolve can make one.
    for (int i = 0; i < I.scene.ngeom; ++i) I.scene.geoms[i].segid = label_of(I.scene.geoms[i]);
    I.scene.flags[mjRND_SEGMENT] = 1;
    I.scene.flags[mjRND_IDCOLOR] = 1;
    if (I.gl_disable) I.gl_disable(kGlMultisample);
    mjr_render(viewport, &I.scene, &I.context);
    mjr_readPixels(I.rgb.data(), nullptr, viewport, &I.context);
    if (I.gl_enable) I.gl_enable(kGlMultisample);
    I.scene.flags[mjRND_SEGMENT] = 0;
    I.scene.flags[mjRND_IDCOLOR] = 0;
    for (int v = 0; v < H; ++v) {
      const size_t src = size_t(H - 1 - v) * W, dst = size_t(v) * W;
      for (int u = 0; u < W; ++u) {
        const unsigned char* p = I.rgb.data() + 3 * (src + u);
        const int code = p[0] | (p[1] << 8) | (p[2] << 16);
        out.label[dst + u] = code - 1;
      }
    }
  }
  return out;
}

}  // namespace gd::render
