// The `gdbench` Python module (docs/python.md): hands, objects and scenes,
// batches of grasps evaluated under a success protocol with the GIL
// released, human keypoint sequences retargeted with the pipeline's
// retargeter, and run folders read into Python objects. Errors arrive as
// Python exceptions with the library's messages: gd::InputError as
// ValueError, results::ResultsError as gdbench.ResultsError.

#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "assets/error.h"
#include "assets/hand_model.h"
#include "assets/io.h"
#include "assets/mesh.h"
#include "assets/mujoco_util.h"
#include "assets/object_set.h"
#include "assets/scene.h"
#include "metrics/object_distance.h"
#include "metrics/success_protocol.h"
#include "results/error.h"
#include "results/run_dir.h"
#include "results/run_store.h"
#include "results/trial_record.h"
#include "retarget/affordance.h"
#include "retarget/human_hand.h"
#include "retarget/kinematic_retarget.h"
#include "retarget/pipeline.h"

namespace py = pybind11;
namespace fs = std::filesystem;

namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A Python object from JSON text, through Python's own parser (numbers,
// strings, lists and dicts as json.loads gives them).
py::object FromJson(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

std::string ShapeOf(const py::array& a) {
  std::string text = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) text += (i ? ", " : "") + std::to_string(a.shape(i));
  return text + (a.ndim() == 1 ? ",)" : ")");
}

// Any numeric array as C-contiguous float64 (a copy when it is not one);
// ValueError for another dtype (strings, objects).
DoubleArray AsDoubles(const py::handle& value, const std::string& name) {
  const py::array a = py::array::ensure(value);
  if (!a) throw py::value_error(fmt::format("{}: expected a numeric array", name));
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b')
    throw py::value_error(fmt::format("{}: expected a numeric array, found dtype {}", name,
                                      py::str(a.dtype()).cast<std::string>()));
  return DoubleArray::ensure(a);
}

// A hand as loaded by the CLI's reader.
struct PyHand {
  std::shared_ptr<const gd::assets::HandModel> model;
};

// An object's convex pieces in its frame O (metres), with their part labels.
struct ObjectData {
  std::string name;
  std::vector<gd::assets::TriangleMesh> pieces;
  std::vector<std::string> piece_labels;
  double mass_kg = 0;  // 0: the protocol's density
};

PyHand LoadHand(const std::string& name_or_path, const std::string& asset_root) {
  gd::assets::HandLoadOptions options;
  if (!asset_root.empty()) options.asset_root = asset_root;
  return PyHand{
      std::make_shared<const gd::assets::HandModel>(gd::assets::LoadHand(name_or_path, options))};
}

// A folder that holds an object (a DexGraspNet object folder, an MJCF or
// URDF, meshes: docs/objects.md), or a mesh file whose groups are its pieces.
ObjectData LoadObject(const fs::path& path, double scale, const fs::path& annotations) {
  if (!(scale > 0) || !std::isfinite(scale))
    throw gd::InputError(fmt::format("{}: scale must be positive, found {}", path.string(), scale));
  ObjectData object;
  object.name = path.filename().string();
  if (fs::is_directory(path)) {
    fs::path folder = fs::absolute(path).lexically_normal();
    if (folder.filename().empty()) folder = folder.parent_path();  // a trailing '/'
    object.name = folder.filename().string();
    const gd::assets::ObjectSet set(folder.parent_path(), annotations);
    gd::assets::RealObject real = set.LoadObject(object.name);
    object.pieces = std::move(real.pieces);
    object.piece_labels = std::move(real.piece_labels);
    if (real.mass) object.mass_kg = real.mass->mass_kg * scale * scale * scale;
  } else {
    object.pieces = gd::assets::ReadMeshGroups(path);
  }
  for (gd::assets::TriangleMesh& piece : object.pieces) piece.vertices *= scale;
  return object;
}

// A compiled hand-object scene under a protocol, shared by every grasp of a
// batch; each worker thread gets its own mjData.
class PyScene {
 public:
  PyScene(const PyHand& hand, const ObjectData& object, const std::string& protocol,
          const py::dict& overrides, std::optional<double> support_z)
      : hand_(hand.model), labels_(object.piece_labels) {
    protocol_ = gd::metrics::SuccessProtocolPreset(protocol);
    ApplyOverrides(overrides);
    if (const auto problem = gd::metrics::ProtocolProblem(protocol_))
      throw gd::InputError(
          fmt::format("protocol '{}': {}: {}", protocol_.name, problem->first, problem->second));
    gd::assets::SceneObject scene_object;
    scene_object.name = object.name;
    scene_object.pieces = object.pieces;
    gd::metrics::ApplyToObject(protocol_, scene_object);
    if (object.mass_kg > 0) scene_object.mass_kg = object.mass_kg;
    gd::assets::SceneOptions options = gd::metrics::SceneOptionsFor(protocol_, hand_->control);
    options.support_z = support_z;
    scene_ = gd::assets::CompileScene(*hand_, scene_object, options);
    distance_ = std::make_shared<const gd::metrics::ObjectDistance>(scene_object.pieces);
  }

  const gd::metrics::SuccessProtocol& protocol() const { return protocol_; }

  // Evaluates grasps i in [0, n) on `threads` threads; results by index.
  std::vector<gd::metrics::SuccessResult> Evaluate(
      const std::vector<gd::metrics::GraspToTest>& grasps, int threads) const {
    std::vector<gd::metrics::SuccessResult> results(grasps.size());
    std::vector<std::string> errors(grasps.size());
    std::atomic<size_t> next{0};
    auto work = [&] {
      gd::assets::DataPtr d(mj_makeData(scene_->model.get()));
      for (size_t i = next++; i < grasps.size(); i = next++) {
        try {
          results[i] = gd::metrics::EvaluateSuccess(protocol_, *scene_, *hand_, grasps[i],
                                                    *distance_, d.get());
        } catch (const std::exception& e) {
          results[i].verdict = gd::metrics::GraspVerdict::kError;
          results[i].outcome = "exception";
          results[i].reason = e.what();
        }
      }
    };
    const int n = std::clamp(threads, 1, static_cast<int>(std::max<size_t>(1, grasps.size())));
    std::vector<std::thread> pool;
    for (int t = 1; t < n; ++t) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
    return results;
  }

  const gd::assets::HandModel& hand() const { return *hand_; }
  bool labelled() const { return !labels_.empty(); }
  const std::vector<std::string>& labels() const { return labels_; }

 private:
  // Protocol fields by name, as a suite's `protocol.<field>=value`.
  void ApplyOverrides(const py::dict& overrides) {
    for (const auto item : overrides) {
      const std::string name = py::str(item.first).cast<std::string>();
      const py::handle value = item.second;
      bool found = false;
      protocol_.ForEachField([&](const char* field, auto& target) {
        if (name != field) return;
        found = true;
        using T = std::decay_t<decltype(target)>;
        try {
          target = value.cast<T>();
        } catch (const py::cast_error&) {
          throw gd::InputError(fmt::format("protocol override '{}': cannot take {}", name,
                                           py::repr(value).cast<std::string>()));
        }
      });
      if (!found)
        throw gd::InputError(
            fmt::format("protocol override '{}': no such field of the success protocol", name));
    }
  }

  std::shared_ptr<const gd::assets::HandModel> hand_;
  std::vector<std::string> labels_;
  gd::metrics::SuccessProtocol protocol_;
  std::shared_ptr<const gd::assets::CompiledScene> scene_;
  std::shared_ptr<const gd::metrics::ObjectDistance> distance_;
};

// Root poses X_OR from N×4×4 matrices or N×7 (x, y, z, qw, qx, qy, qz).
std::vector<Eigen::Isometry3d> PosesOf(const py::handle& value) {
  const DoubleArray a = AsDoubles(value, "poses");
  const bool matrices = a.ndim() == 3 && a.shape(1) == 4 && a.shape(2) == 4;
  const bool vectors = a.ndim() == 2 && a.shape(1) == 7;
  if (!matrices && !vectors)
    throw py::value_error(fmt::format(
        "poses: expected N×4×4 or N×7 (x, y, z, qw, qx, qy, qz), found {}", ShapeOf(a)));
  const double* p = a.data();
  std::vector<Eigen::Isometry3d> poses(a.shape(0), Eigen::Isometry3d::Identity());
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    Eigen::Isometry3d& X = poses[i];
    if (matrices) {
      const double* m = p + 16 * i;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) X.matrix()(r, c) = m[4 * r + c];
    } else {
      const double* v = p + 7 * i;
      Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
      // A zero or non-finite quaternion stays non-finite: the grasp is refused, not guessed.
      X.linear() = q.norm() > 0 ? q.normalized().toRotationMatrix()
                                : Eigen::Matrix3d::Constant(std::nan(""));
      X.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    }
  }
  return poses;
}

std::vector<std::vector<double>> JointsOf(const py::handle& value, size_t n, size_t dof) {
  const DoubleArray a = AsDoubles(value, "joints");
  if (a.ndim() != 2 || static_cast<size_t>(a.shape(0)) != n ||
      static_cast<size_t>(a.shape(1)) != dof)
    throw py::value_error(fmt::format(
        "joints: expected ({}, {}) (one row per pose, the hand's joint_names order), found {}", n,
        dof, ShapeOf(a)));
  std::vector<std::vector<double>> joints(n);
  for (size_t i = 0; i < n; ++i) joints[i].assign(a.data() + i * dof, a.data() + (i + 1) * dof);
  return joints;
}

py::dict EvaluateBatch(const PyScene& scene, const py::handle& poses_in,
                       const py::handle& joints_in, int threads) {
  const std::vector<Eigen::Isometry3d> poses = PosesOf(poses_in);
  const std::vector<std::vector<double>> joints =
      JointsOf(joints_in, poses.size(), scene.hand().joints.size());
  std::vector<gd::metrics::GraspToTest> grasps(poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    grasps[i].grasp = {poses[i], joints[i]};
    grasps[i].contacts_per_piece = scene.labelled();
  }
  std::vector<gd::metrics::SuccessResult> results;
  {
    py::gil_scoped_release release;
    results = scene.Evaluate(grasps, threads);
  }
  const size_t n = results.size();
  py::array_t<bool> success(n);
  py::array_t<double> penetration(n), translation(n), rotation(n), sim_seconds(n);
  py::array_t<int64_t> contacts(n);
  py::list verdicts, outcomes, reasons, diagnostics;
  for (size_t i = 0; i < n; ++i) {
    const gd::metrics::SuccessResult& r = results[i];
    const char* verdict = r.verdict == gd::metrics::GraspVerdict::kHeld     ? "held"
                          : r.verdict == gd::metrics::GraspVerdict::kFailed ? "failed"
                                                                            : "error";
    success.mutable_at(i) = r.verdict == gd::metrics::GraspVerdict::kHeld;
    penetration.mutable_at(i) = 1e3 * r.penetration_max;
    double max_translation = r.squeeze_max_translation, max_rotation = r.squeeze_max_rotation;
    for (const gd::metrics::DirectionOutcome& o : r.directions) {
      max_translation = std::max(max_translation, o.max_translation);
      max_rotation = std::max(max_rotation, o.max_rotation);
    }
    translation.mutable_at(i) = 1e3 * max_translation;
    rotation.mutable_at(i) = max_rotation * 180 / M_PI;
    sim_seconds.mutable_at(i) = r.sim_seconds;
    contacts.mutable_at(i) = r.n_contacts;
    verdicts.append(verdict);
    outcomes.append(r.outcome);
    reasons.append(r.reason);
    py::dict d;
    d["contacts_per_link"] = r.contacts_per_link;
    d["squeeze_delta"] = r.squeeze_delta;
    d["start_penetration_mm"] = 1e3 * r.start_penetration;
    d["self_collision"] = r.self_collision;
    d["steps"] = r.steps;
    py::list directions;
    for (const gd::metrics::DirectionOutcome& o : r.directions) {
      py::dict od;
      od["direction"] = std::vector<double>{o.direction.x(), o.direction.y(), o.direction.z()};
      od["held"] = o.held;
      od["max_translation_mm"] = 1e3 * o.max_translation;
      od["max_rotation_deg"] = o.max_rotation * 180 / M_PI;
      od["contact_at_end"] = o.contact_at_end;
      od["fingers_at_end"] = o.fingers_at_end;
      directions.append(od);
    }
    d["directions"] = directions;
    if (scene.labelled()) d["contacts_per_piece"] = r.contacts_per_piece;
    diagnostics.append(d);
  }
  py::dict out;
  out["verdict"] = verdicts;
  out["success"] = success;
  out["outcome"] = outcomes;
  out["reason"] = reasons;
  out["penetration_max_mm"] = penetration;
  out["max_translation_mm"] = translation;
  out["max_rotation_deg"] = rotation;
  out["n_contacts"] = contacts;
  out["sim_seconds"] = sim_seconds;
  out["diagnostics"] = diagnostics;
  return out;
}

// The pipeline's stage 4 on a keypoint sequence: the global scale from the
// first frame, then every frame warm-started from the one before.
py::dict Retarget(const PyHand& hand, const py::handle& keypoints_in, const std::string& grasp_type,
                  bool right_hand) {
  const DoubleArray a = AsDoubles(keypoints_in, "keypoints");
  if (a.ndim() != 3 || a.shape(1) != 21 || a.shape(2) != 3 || a.shape(0) < 1)
    throw py::value_error(fmt::format(
        "keypoints: expected T×21×3 (OpenPose/MediaPipe order, metres), found {}", ShapeOf(a)));
  const size_t T = a.shape(0);
  std::vector<gd::retarget::HandKeypoints> frames(T);
  for (size_t t = 0; t < T; ++t)
    for (int k = 0; k < 21; ++k) {
      const double* p = a.data() + (t * 21 + k) * 3;
      frames[t][k] = Eigen::Vector3d(p[0], p[1], p[2]);
      if (!frames[t][k].allFinite())
        throw py::value_error(fmt::format("keypoints[{}, {}]: not finite", t, k));
    }
  const gd::assets::HandModel& model = *hand.model;
  const gd::retarget::FingerMapping mapping = gd::retarget::InferFingerMapping(model);
  if (mapping.parallel_jaw)
    throw gd::InputError(fmt::format(
        "hand '{}' is a parallel jaw: the pipeline gives it a pinch pose, not joint angles",
        model.name));
  const gd::retarget::GraspType type = grasp_type.empty()
                                           ? gd::retarget::GraspType::kMediumWrap
                                           : gd::retarget::ParseGraspType(grasp_type, "grasp_type");
  const auto steps = static_cast<py::ssize_t>(T);
  py::array_t<double> q(
      std::vector<py::ssize_t>{steps, static_cast<py::ssize_t>(model.joints.size())});
  py::array_t<double> root(std::vector<py::ssize_t>{steps, 4, 4});
  py::array_t<double> loss(T), tip_error(T);
  double scale = 0;
  {
    py::gil_scoped_release release;
    const gd::retarget::PipelineOptions options;
    gd::retarget::RetargetSetup setup =
        gd::retarget::MakeRetargetSetup(model, mapping, type, options.taxonomy);
    auto human = [&](size_t t) { return gd::retarget::HumanVectors(setup, frames[t], right_hand); };
    gd::retarget::RetargetOptions scale_options = options.retarget;
    scale_options.optimise_scale = true;
    scale_options.smoothness = 0;
    scale_options.max_evaluations = std::max(options.retarget.max_evaluations, 500);
    scale = setup.retargeter
                ->Solve(human(0), setup.weights, model.OpenJoints(), options.initial_scale,
                        scale_options)
                .scale;
    gd::retarget::RetargetOptions frame_options = options.retarget;
    frame_options.optimise_scale = false;
    std::vector<double> q_prev = model.OpenJoints();
    const Eigen::Isometry3d X_GR = model.X_RG.inverse();
    auto q_out = q.mutable_unchecked<2>();
    auto root_out = root.mutable_unchecked<3>();
    for (size_t t = 0; t < T; ++t) {
      const gd::retarget::RetargetFrameResult r =
          setup.retargeter->Solve(human(t), setup.weights, q_prev, scale, frame_options);
      q_prev = r.q;
      for (size_t j = 0; j < r.q.size(); ++j) q_out(t, j) = r.q[j];
      const Eigen::Matrix4d X = (gd::retarget::PalmFrame(frames[t], right_hand) * X_GR).matrix();
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) root_out(t, i, j) = X(i, j);
      double sum = 0;
      int n = 0;
      for (size_t i = 0; i < r.errors.size(); ++i)
        if (setup.tip_vectors[i]) sum += r.errors[i], ++n;
      loss.mutable_at(t) = r.vector_loss;
      tip_error.mutable_at(t) = n > 0 ? 1e3 * sum / n : 0;
    }
  }
  py::dict out;
  out["q"] = q;
  out["root_pose"] = root;
  out["scale"] = scale;
  out["loss"] = loss;
  out["tip_error_mm"] = tip_error;
  return out;
}

py::dict TrialDict(const gd::results::TrialRecord& r) {
  py::dict d;
  d["trial_id"] = r.trial_id;
  d["config_hash"] = r.config_hash;
  d["benchmark"] = r.benchmark;
  d["split"] = r.split;
  d["hand"] = r.hand;
  d["method"] = r.method;
  d["variant"] = r.variant;
  d["demos"] = r.demos;
  d["object"] = r.object;
  d["task"] = r.task;
  d["grasp_index"] = r.grasp_index;
  d["seed"] = r.seed;
  d["status"] = gd::results::ToString(r.status);
  d["outcome"] = r.outcome;
  d["reason"] = r.reason;
  d["metrics"] = r.metrics;
  d["timings"] = r.timings;
  d["details"] = r.details_json.empty() ? py::object(py::none()) : FromJson(r.details_json);
  return d;
}

// A run folder (results.sqlite, summary.json, config.resolved.yaml).
class PyRun {
 public:
  explicit PyRun(const fs::path& dir) : dir_(dir) {
    records_ = gd::results::OpenRun(dir).LoadAll();
  }

  py::list Trials() const {
    py::list out;
    for (const gd::results::TrialRecord& r : records_) out.append(TrialDict(r));
    return out;
  }

  // Columns: the keys as lists of str or int64 arrays, each metric and
  // timing a float64 array (NaN where a trial lacks it).
  py::dict Columns() const {
    const size_t n = records_.size();
    py::dict out;
    auto text = [&](const char* name, auto get) {
      py::list column;
      for (const gd::results::TrialRecord& r : records_) column.append(get(r));
      out[name] = column;
    };
    text("trial_id", [](const auto& r) { return r.trial_id; });
    text("benchmark", [](const auto& r) { return r.benchmark; });
    text("split", [](const auto& r) { return r.split; });
    text("hand", [](const auto& r) { return r.hand; });
    text("method", [](const auto& r) { return r.method; });
    text("variant", [](const auto& r) { return r.variant; });
    text("demos", [](const auto& r) { return r.demos; });
    text("object", [](const auto& r) { return r.object; });
    text("task", [](const auto& r) { return r.task; });
    text("status", [](const auto& r) { return gd::results::ToString(r.status); });
    text("outcome", [](const auto& r) { return r.outcome; });
    py::array_t<int64_t> grasp_index(n);
    for (size_t i = 0; i < n; ++i) grasp_index.mutable_at(i) = records_[i].grasp_index;
    out["grasp_index"] = grasp_index;
    auto numbers = [&](const char* prefix, auto member) {
      std::set<std::string> keys;
      for (const gd::results::TrialRecord& r : records_)
        for (const auto& [key, value] : r.*member) keys.insert(key);
      for (const std::string& key : keys) {
        py::array_t<double> column(n);
        for (size_t i = 0; i < n; ++i) {
          const auto& values = records_[i].*member;
          const auto it = values.find(key);
          column.mutable_at(i) = it == values.end() ? std::nan("") : it->second;
        }
        out[py::str(prefix + key)] = column;
      }
    };
    numbers("", &gd::results::TrialRecord::metrics);
    numbers("timing_", &gd::results::TrialRecord::timings);
    return out;
  }

  py::object Summary() const { return FromJson(ReadText(dir_ / "summary.json")); }
  std::string Config() const { return ReadText(dir_ / "config.resolved.yaml"); }
  size_t size() const { return records_.size(); }

 private:
  static std::string ReadText(const fs::path& path) {
    if (!fs::exists(path))
      throw gd::results::ResultsError(
          fmt::format("{}: no such file (the run has not finished?)", path.string()));
    return gd::assets::ReadFileBytes(path);
  }

  fs::path dir_;
  std::vector<gd::results::TrialRecord> records_;
};

}  // namespace

PYBIND11_MODULE(gdbench, m) {
  m.doc() =
      "GraspDreamer Bench from Python: load hands and objects, evaluate batches of grasps under "
      "a success protocol, retarget human keypoints, read run folders (docs/python.md).";
  py::register_exception<gd::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<gd::results::ResultsError>(m, "ResultsError", PyExc_RuntimeError);

  py::class_<PyHand>(m, "Hand", "A robot hand: a built-in name, or a URDF or MJCF file.")
      .def(py::init(&LoadHand), py::arg("name_or_path"), py::arg("asset_root") = "",
           "Loads 'allegro', 'shadow', 'robotiq-2f85', or a URDF/MJCF path (asset_root: where "
           "an MJCF's meshes are, when its meshdir points elsewhere).")
      .def_property_readonly("name", [](const PyHand& h) { return h.model->name; })
      .def_property_readonly(
          "joint_names",
          [](const PyHand& h) {
            std::vector<std::string> names;
            for (const auto& j : h.model->joints) names.push_back(j.name);
            return names;
          },
          "The order of a joints array's columns.")
      .def_property_readonly("dof", [](const PyHand& h) { return h.model->joints.size(); })
      .def_property_readonly(
          "joint_limits",
          [](const PyHand& h) {
            py::array_t<double> limits(
                std::vector<py::ssize_t>{static_cast<py::ssize_t>(h.model->joints.size()), 2});
            for (size_t j = 0; j < h.model->joints.size(); ++j) {
              limits.mutable_at(j, 0) = h.model->joints[j].lower;
              limits.mutable_at(j, 1) = h.model->joints[j].upper;
            }
            return limits;
          },
          "dof×2: lower and upper limit of each joint (rad, or m for a slide).")
      .def(
          "open_joints", [](const PyHand& h) { return h.model->OpenJoints(); },
          "The open hand: each joint at the end of its range nearest 0.")
      .def("__repr__", [](const PyHand& h) {
        return fmt::format("<gdbench.Hand '{}' with {} joints>", h.model->name,
                           h.model->joints.size());
      });

  py::class_<ObjectData>(m, "Object", "An object's convex pieces in its frame O, in metres.")
      .def(py::init(&LoadObject), py::arg("path"), py::arg("scale") = 1.0,
           py::arg("annotations") = fs::path(),
           "Loads a folder that holds an object (a DexGraspNet object folder with "
           "coacd/decomposed.obj, an object MJCF/URDF, meshes: docs/objects.md) or a mesh "
           "file whose groups are its pieces, scaled by `scale` (DexGraspNet's grasps carry "
           "one); annotations: a folder of <code>/parts.json.")
      .def_readonly("name", &ObjectData::name)
      .def_readonly("piece_labels", &ObjectData::piece_labels)
      .def_readonly("mass_kg", &ObjectData::mass_kg,
                    "The object's own mass; 0: the protocol's density.")
      .def_property_readonly("num_pieces", [](const ObjectData& o) { return o.pieces.size(); })
      .def_property_readonly(
          "bounds",
          [](const ObjectData& o) {
            Eigen::AlignedBox3d box;
            for (const auto& piece : o.pieces) box.extend(piece.Bounds());
            py::array_t<double> b(std::vector<py::ssize_t>{2, 3});
            for (int k = 0; k < 3; ++k) {
              b.mutable_at(0, k) = box.min()[k];
              b.mutable_at(1, k) = box.max()[k];
            }
            return b;
          },
          "2×3: the lowest and highest corner of the pieces' bounding box (m).")
      .def("__repr__", [](const ObjectData& o) {
        return fmt::format("<gdbench.Object '{}' with {} pieces>", o.name, o.pieces.size());
      });

  py::class_<PyScene>(m, "Scene",
                      "A hand and an object compiled under a success protocol (the object at "
                      "the identity of the world frame).")
      .def(py::init<const PyHand&, const ObjectData&, const std::string&, const py::dict&,
                    std::optional<double>>(),
           py::arg("hand"), py::arg("object"), py::arg("protocol") = "dexgraspnet",
           py::arg("overrides") = py::dict(), py::arg("support_z") = py::none(),
           "protocol: a preset (dexgraspnet, dexgraspnet-isaac, dexgraspbench, jaw-lift-shake, "
           "postgrasp); overrides: its fields by name, as a suite's protocol.<field>; "
           "support_z: a table at z = support_z (m), none by default.")
      .def("evaluate", &EvaluateBatch, py::arg("poses"), py::arg("joints"), py::arg("threads") = 1,
           "Evaluates N grasps: poses N×4×4 or N×7 (x, y, z, qw, qx, qy, qz: the hand root in "
           "the object's frame, m), joints N×dof in Hand.joint_names order. The GIL is released "
           "and `threads` threads share the batch. Returns a dict of per-grasp results: "
           "verdict, outcome, reason (lists of str), success (bool array), penetration_max_mm, "
           "max_translation_mm, max_rotation_deg, n_contacts, sim_seconds (arrays) and "
           "diagnostics (a list of dicts).")
      .def_property_readonly(
          "protocol",
          [](const PyScene& s) {
            py::dict fields;
            gd::metrics::SuccessProtocol p = s.protocol();
            p.ForEachField([&](const char* name, const auto& value) { fields[name] = value; });
            return fields;
          },
          "The protocol's fields, overrides applied.");

  m.def(
      "evaluate",
      [](const PyHand& hand, const ObjectData& object, const py::handle& poses,
         const py::handle& joints, const std::string& protocol, const py::dict& overrides,
         std::optional<double> support_z, int threads) {
        return EvaluateBatch(PyScene(hand, object, protocol, overrides, support_z), poses, joints,
                             threads);
      },
      py::arg("hand"), py::arg("object"), py::arg("poses"), py::arg("joints"),
      py::arg("protocol") = "dexgraspnet", py::arg("overrides") = py::dict(),
      py::arg("support_z") = py::none(), py::arg("threads") = 1,
      "Scene(hand, object, protocol, overrides, support_z).evaluate(poses, joints, threads).");

  m.def("retarget", &Retarget, py::arg("hand"), py::arg("keypoints"), py::arg("grasp_type") = "",
        py::arg("right_hand") = true,
        "Retargets T×21×3 human keypoints (OpenPose/MediaPipe order, metres) to the hand with "
        "the pipeline's vector retargeter: the scale from frame 0, then each frame "
        "warm-started from the one before. grasp_type: a taxonomy name weighting the vectors "
        "(default MediumWrap). Returns q (T×dof), root_pose (T×4×4, in the keypoints' frame), "
        "scale, loss and tip_error_mm (T).");

  py::class_<PyRun>(m, "Run", "A run folder written by gdbench run or eval.")
      .def(py::init<const fs::path&>(), py::arg("dir"))
      .def("trials", &PyRun::Trials,
           "Every trial as a dict (keys, status, outcome, reason, metrics, timings, details).")
      .def("columns", &PyRun::Columns,
           "The trials as columns: keys as lists, metrics and timings (timing_<name>) as "
           "float64 arrays with NaN where a trial lacks one; pandas.DataFrame(run.columns()).")
      .def("summary", &PyRun::Summary, "summary.json as a dict.")
      .def("config", &PyRun::Config, "config.resolved.yaml as text.")
      .def("__len__", &PyRun::size);
}
