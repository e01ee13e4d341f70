#include "assets/grasp_formats.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "assets/dexgraspnet.h"
#include "assets/error.h"
#include "assets/io.h"
#include "assets/npy.h"
#include "assets/npz.h"
#include "assets/object_set.h"
#include "assets/pickle.h"
#include "assets/taskgrasp.h"

namespace gd::assets {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

Json ReadJson(const fs::path& path) {
  try {
    return Json::parse(ReadFileBytes(path));
  } catch (const Json::exception& e) {
    throw InputError(fmt::format("{}: expected JSON: {}", path.string(), e.what()));
  }
}

std::string Found(const Json& value) {
  std::string text = value.dump();
  return text.size() > 80 ? text.substr(0, 77) + "..." : text;
}

// The JSON text of an id that may be written as a string or a number.
std::string IdText(const Json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number_integer()) return std::to_string(value.get<int64_t>());
  return "";
}

Eigen::Matrix3d RotationFromAxisAngle(const Eigen::Vector3d& v) {
  const double angle = v.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, v / angle).toRotationMatrix();
}

Eigen::Vector3d BoundingBoxCentre(const RealObject& object) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const TriangleMesh& piece : object.pieces) {
    if (piece.vertices.cols() == 0) continue;
    lo = lo.cwiseMin(piece.vertices.rowwise().minCoeff());
    hi = hi.cwiseMax(piece.vertices.rowwise().maxCoeff());
  }
  return (lo + hi) / 2;
}

// DexGYS (Grasp as You Say): test.py's raw_results.json (predictions N×1×28)
// and matched_results.json (one 28-vector). The 22 joints follow
// UniDexGrasp's Shadow MJCF chain; the frame is the OakInk mesh re-centred
// at its bounding box (eval_utils.py), so X_OR = T(centre) · X_O'R.
GraspFormatResult ReadDexGys(const fs::path& path, const GraspFormatOptions& options) {
  static const char* const kJoints[22] = {
      "robot0:FFJ3", "robot0:FFJ2", "robot0:FFJ1", "robot0:FFJ0", "robot0:MFJ3", "robot0:MFJ2",
      "robot0:MFJ1", "robot0:MFJ0", "robot0:RFJ3", "robot0:RFJ2", "robot0:RFJ1", "robot0:RFJ0",
      "robot0:LFJ4", "robot0:LFJ3", "robot0:LFJ2", "robot0:LFJ1", "robot0:LFJ0", "robot0:THJ4",
      "robot0:THJ3", "robot0:THJ2", "robot0:THJ1", "robot0:THJ0"};
  // DexGYS's intentions (task_dex_datasets.py's intend_fun).
  static const std::map<int, std::string> kTasks = {
      {1, "use"}, {2, "hold"}, {3, "lift"}, {4, "handover"}};
  if (options.objects.empty())
    throw InputError(fmt::format(
        "{}: DexGYS poses are relative to the centre of each object mesh's bounding box: give "
        "the objects (an object set with a folder per obj_id) to find it",
        path.string()));
  const ObjectSet objects(options.objects);
  std::map<std::string, Eigen::Vector3d> centres;
  const Json records = ReadJson(path);
  if (!records.is_array())
    throw InputError(
        fmt::format("{}: expected a list of records, found {}", path.string(), Found(records)));
  GraspFormatResult result;
  for (size_t r = 0; r < records.size(); ++r) {
    const Json& record = records[r];
    const std::string where = fmt::format("{}: record {}", path.string(), r);
    auto fail = [&](const std::string& key, const std::string& message) {
      throw InputError(fmt::format("{}: key '{}': {}", where, key, message));
    };
    if (!record.is_object())
      throw InputError(fmt::format("{}: expected an object, found {}", where, Found(record)));
    for (const char* key : {"obj_id", "action_id", "predictions"})
      if (!record.contains(key)) fail(key, "missing");
    const std::string object = IdText(record["obj_id"]);
    if (object.empty())
      fail("obj_id", "expected an object id (string or integer), found " + Found(record["obj_id"]));
    int action = -1;
    if (record["action_id"].is_number_integer()) action = record["action_id"].get<int>();
    if (record["action_id"].is_string() &&
        record["action_id"].get<std::string>().find_first_not_of("0123456789") ==
            std::string::npos &&
        !record["action_id"].get<std::string>().empty())
      action = std::stoi(record["action_id"].get<std::string>());
    if (!kTasks.count(action))
      fail("action_id",
           "expected an intention 1 (use), 2 (hold), 3 (lift) or 4 (hand over), found " +
               Found(record["action_id"]));
    // matched_results: one 28-vector; raw_results: a list of (1×)28-vectors.
    const Json& predictions = record["predictions"];
    std::vector<const Json*> vectors;
    if (predictions.is_array() && !predictions.empty() && predictions[0].is_number()) {
      vectors.push_back(&predictions);
    } else if (predictions.is_array()) {
      for (const Json& p : predictions)
        vectors.push_back(p.is_array() && p.size() == 1 && p[0].is_array() ? &p[0] : &p);
    }
    if (vectors.empty())
      fail("predictions",
           "expected 28-vectors [t, axis-angle, 22 joints], found " + Found(predictions));
    if (!centres.count(object)) {
      try {
        centres[object] = BoundingBoxCentre(objects.LoadObject(object));
      } catch (const InputError& e) {
        throw InputError(fmt::format("{}: obj_id '{}': {}", where, object, e.what()));
      }
    }
    for (size_t k = 0; k < vectors.size(); ++k) {
      const Json& v = *vectors[k];
      if (!v.is_array() || v.size() != 28 || !std::all_of(v.begin(), v.end(), [](const Json& x) {
            return x.is_number() && std::isfinite(x.get<double>());
          }))
        fail(fmt::format("predictions[{}]", k),
             "expected 28 finite numbers [t, axis-angle, 22 joints], found " + Found(v));
      ImportedGrasp grasp;
      grasp.line = static_cast<int>(r);
      grasp.object = object;
      grasp.task = kTasks.at(action);
      grasp.hand = options.hand.empty() ? "shadow" : options.hand;
      Eigen::Isometry3d X_CR = Eigen::Isometry3d::Identity();  // C: the box-centred frame
      X_CR.translation() << v[0].get<double>(), v[1].get<double>(), v[2].get<double>();
      X_CR.linear() =
          RotationFromAxisAngle({v[3].get<double>(), v[4].get<double>(), v[5].get<double>()});
      grasp.X_OR = Eigen::Translation3d(centres.at(object)) * X_CR;
      for (int j = 0; j < 22; ++j) grasp.joints.emplace_back(kJoints[j], v[6 + j].get<double>());
      grasp.seed_index = static_cast<int>(k);
      result.grasps.push_back(std::move(grasp));
    }
  }
  return result;
}

// DexDiffuser: sample.py's res_diffuser.pkl. The 16 joints are in the
// pytorch_kinematics order of its Allegro URDF (index, middle and ring
// swapped: q_transfer_o2s); DexGraspNet objects were sampled at five scales,
// one block of N/5 grasps each (the scale_list it writes does not line up).
GraspFormatResult ReadDexDiffuser(const fs::path& path, const GraspFormatOptions& options) {
  static const int kJointOrder[16] = {8, 9, 10, 11, 4, 5, 6, 7, 0, 1, 2, 3, 12, 13, 14, 15};
  static const double kScales[5] = {0.06, 0.08, 0.1, 0.12, 0.15};
  const PyValue root = Unpickle(ReadFileBytes(path), path.string());
  const std::string where = path.string();
  if (root.kind() != PyValue::Kind::kDict)
    throw InputError(
        fmt::format("{}: expected a dict with 'sample_qpos', found {}", where, root.TypeName()));
  const PyValue* samples = root.Find("sample_qpos");
  if (!samples || samples->kind() != PyValue::Kind::kDict)
    throw InputError(
        fmt::format("{}: key 'sample_qpos': expected a dict of object code to an "
                    "N×25 array, found {}",
                    where, samples ? samples->TypeName() : "nothing"));
  const bool scaled = root.Find("scale_list") != nullptr;
  GraspFormatResult result;
  for (const auto& [key, value] : samples->Entries()) {
    if (key.kind() != PyValue::Kind::kStr)
      throw InputError(fmt::format("{}: sample_qpos: expected object codes as keys, found {}",
                                   where, key.DebugString()));
    const std::string& code = key.AsString();
    const std::string at = fmt::format("{}: sample_qpos['{}']", where, code);
    if (value.kind() != PyValue::Kind::kNdArray || value.AsNdArray().IsObject() ||
        value.AsNdArray().shape.size() != 2 || value.AsNdArray().shape[1] != 25)
      throw InputError(fmt::format(
          "{}: expected an N×25 numeric array [t, 6-D rotation, 16 joints], found {} {}", at,
          value.TypeName(),
          value.kind() == PyValue::Kind::kNdArray ? value.AsNdArray().ShapeString() : ""));
    const NdArray& array = value.AsNdArray();
    const std::vector<double> numbers = array.ToDoubles();
    const int64_t n = array.shape[0];
    if (scaled && n % 5 != 0)
      throw InputError(fmt::format(
          "{}: {} grasps are not five equal scale blocks (0.06 to 0.15), as sample.py writes "
          "them for DexGraspNet objects",
          at, n));
    for (int64_t i = 0; i < n; ++i) {
      const double* v = numbers.data() + i * 25;
      if (!std::all_of(v, v + 25, [](double x) { return std::isfinite(x); }))
        throw InputError(fmt::format("{}: grasp {}: not finite", at, i));
      ImportedGrasp grasp;
      grasp.line = static_cast<int>(i);
      grasp.object = code;
      grasp.hand = options.hand.empty() ? "allegro" : options.hand;
      grasp.X_OR.translation() << v[0], v[1], v[2];
      grasp.X_OR.linear() = RotationFromTwoColumns({v[3], v[4], v[5]}, {v[6], v[7], v[8]});
      for (int j = 0; j < 16; ++j)
        grasp.joints.emplace_back(fmt::format("joint_{}.0", kJointOrder[j]), v[9 + j]);
      const int64_t block = scaled ? n / 5 : n;
      if (scaled) grasp.scale = kScales[i / block];
      grasp.seed_index = static_cast<int>(i % block);
      result.grasps.push_back(std::move(grasp));
    }
  }
  return result;
}

// One DexGraspNet-style record dict as a line.
ImportedGrasp FromRecord(const PyValue& record, int index, const std::string& where,
                         const std::string& object, const std::string& hand) {
  const GraspRecord parsed = ParseGraspRecord(record, index, where);
  if (!parsed.invalid_reason.empty()) throw InputError(parsed.invalid_reason);
  ImportedGrasp grasp;
  grasp.line = index;
  grasp.object = object;
  grasp.hand = hand;
  grasp.X_OR = parsed.X_OR;
  grasp.joints = parsed.joints;
  grasp.scale = parsed.scale;
  grasp.seed_index = index;
  return grasp;
}

// UniDexGrasp's grasp dataset: <root>/<a>/<b>/NNNNN.npz, object code "a-b"
// (DexGraspNet's), qpos a pickled dict in DexGraspNet's keys (WRJR* static
// x-y-z Euler angles), scale the inverse of the object's scale.
GraspFormatResult ReadUniDexGrasp(const fs::path& path, const GraspFormatOptions& options) {
  std::vector<std::pair<std::string, fs::path>> files;  // (object code, file)
  if (fs::is_directory(path)) {
    for (const auto& entry : fs::recursive_directory_iterator(path))
      if (entry.is_regular_file() && entry.path().extension() == ".npz") {
        std::string code = entry.path().parent_path().lexically_relative(path).generic_string();
        std::replace(code.begin(), code.end(), '/', '-');
        files.emplace_back(code, entry.path());
      }
    std::sort(files.begin(), files.end());
    if (files.empty()) throw InputError(fmt::format("{}: holds no .npz grasp file", path.string()));
  } else {
    files.emplace_back(
        options.object.empty() ? path.parent_path().filename().string() : options.object, path);
  }
  GraspFormatResult result;
  std::map<std::string, int> count;
  for (const auto& [code, file] : files) {
    const std::string where = file.string();
    const NdArray qpos = ReadNpzArray(file, "qpos");
    const NdArray scale = ReadNpzArray(file, "scale");
    if (!qpos.IsObject() || qpos.objects.size() != 1)
      throw InputError(
          fmt::format("{}: key 'qpos': expected a dict saved as a 0-d object "
                      "array, found dtype {} shape {}",
                      where, qpos.dtype, qpos.ShapeString()));
    const std::vector<double> inverse = scale.ToDoubles();
    if (inverse.size() != 1 || !(inverse[0] > 0) || !std::isfinite(inverse[0]))
      throw InputError(fmt::format(
          "{}: key 'scale': expected one positive number (1 / the object's scale), found {} "
          "values{}",
          where, inverse.size(), inverse.empty() ? "" : fmt::format(", first {}", inverse[0])));
    const PyValue record = PyValue::Dict({{PyValue::Str("qpos"), qpos.objects[0]},
                                          {PyValue::Str("scale"), PyValue::Float(1 / inverse[0])}});
    result.grasps.push_back(FromRecord(record, count[code]++, where, code, options.hand));
  }
  return result;
}

GraspFormatResult ReadDexGraspNet(const fs::path& path, const GraspFormatOptions& options) {
  const NdArray records = ReadNpy(path);
  if (!records.IsObject())
    throw InputError(fmt::format("{}: expected an object array of record dicts, found dtype {}",
                                 path.string(), records.dtype));
  const std::string object = options.object.empty() ? path.stem().string() : options.object;
  GraspFormatResult result;
  for (size_t i = 0; i < records.objects.size(); ++i)
    result.grasps.push_back(FromRecord(records.objects[i], static_cast<int>(i),
                                       fmt::format("{}: record {}", path.string(), i), object,
                                       options.hand));
  return result;
}

// GraspMolmo: eval_tg.py's results JSON, {fold: {"results": {"<obj>-<view>-<task>":
// {"pred_grasp_id": id or null, ...}}}}. Views of one (object, task) become
// its seeds, in file order.
GraspFormatResult ReadGraspMolmo(const fs::path& path, const GraspFormatOptions& options) {
  const Json root = ReadJson(path);
  if (!root.is_object() || root.empty())
    throw InputError(
        fmt::format("{}: expected an object of folds, found {}", path.string(), Found(root)));
  std::vector<std::string> folds;
  for (const auto& [fold, value] : root.items()) folds.push_back(fold);
  std::string fold = options.fold;
  if (fold.empty()) {
    if (folds.size() != 1)
      throw InputError(fmt::format("{}: holds folds {}: name the one to import", path.string(),
                                   fmt::join(folds, ", ")));
    fold = folds[0];
  }
  if (!root.contains(fold))
    throw InputError(fmt::format("{}: has no fold '{}' (it has {})", path.string(), fold,
                                 fmt::join(folds, ", ")));
  const Json& entries = root[fold].contains("results") ? root[fold]["results"] : Json();
  if (!entries.is_object())
    throw InputError(fmt::format("{}: fold '{}': key 'results': expected an object, found {}",
                                 path.string(), fold, Found(entries)));
  GraspFormatResult result;
  std::map<std::string, int> views;
  int r = 0;
  for (const auto& [key, value] : entries.items()) {
    const std::string where = fmt::format("{}: fold '{}': result '{}'", path.string(), fold, key);
    const size_t last = key.rfind('-');
    const size_t view =
        last == std::string::npos || last == 0 ? std::string::npos : key.rfind('-', last - 1);
    if (view == std::string::npos || view == 0 || last + 1 == key.size())
      throw InputError(fmt::format("{}: expected a key <object>-<view>-<task>", where));
    if (!value.is_object() || !value.contains("pred_grasp_id"))
      throw InputError(fmt::format("{}: key 'pred_grasp_id': missing", where));
    const Json& id = value["pred_grasp_id"];
    ++r;
    if (id.is_null()) {
      result.skipped.push_back(fmt::format("{}: no prediction (null)", where));
      continue;
    }
    if (!id.is_number_integer() || id.get<int64_t>() < 0)
      throw InputError(fmt::format(
          "{}: key 'pred_grasp_id': expected a candidate id (integer >= 0) or null, found {}",
          where, Found(id)));
    ImportedGrasp grasp;
    grasp.line = r;
    grasp.object = key.substr(0, view);
    grasp.task = key.substr(last + 1);
    grasp.hand = options.hand;
    grasp.grasp_id = id.get<int>();
    grasp.seed_index = views[grasp.object + "\n" + grasp.task]++;
    result.grasps.push_back(std::move(grasp));
  }
  return result;
}

// GCNGrasp's eval.py --save: results2_ap/results.pkl, {'probs': {obj: {task:
// [p, ...]}}, ...}, one probability per line of the split for (obj, task),
// in the split file's order (the test loader does not shuffle).
GraspFormatResult ReadGcnGrasp(const fs::path& path, const GraspFormatOptions& options) {
  if (options.split.empty())
    throw InputError(fmt::format(
        "{}: GCNGrasp's probabilities follow the lines of the split file they were made on: "
        "give that split file (e.g. splits_final/t/0/test_split.txt)",
        path.string()));
  std::map<std::pair<std::string, std::string>, std::vector<int>> split_ids;
  {
    std::ifstream in(options.split);
    if (!in) throw InputError(fmt::format("{}: cannot be read", options.split.string()));
    std::string text;
    for (int line = 1; std::getline(in, text); ++line) {
      if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
      const TaskGraspLabel label =
          ParseTaskGraspLabelLine(text, fmt::format("{}:{}", options.split.string(), line));
      split_ids[{label.object, label.task}].push_back(label.grasp_id);
    }
  }
  const PyValue root = Unpickle(ReadFileBytes(path), path.string());
  if (root.kind() != PyValue::Kind::kDict || !root.Find("probs") ||
      root.At("probs").kind() != PyValue::Kind::kDict)
    throw InputError(fmt::format(
        "{}: key 'probs': expected a dict of object to a dict of task to probabilities "
        "(results2_ap/results.pkl), found {}",
        path.string(),
        root.kind() == PyValue::Kind::kDict && root.Find("probs") ? root.At("probs").TypeName()
                                                                  : root.TypeName()));
  GraspFormatResult result;
  for (const auto& [object_key, tasks] : root.At("probs").Entries()) {
    const std::string object =
        object_key.kind() == PyValue::Kind::kStr ? object_key.AsString() : "";
    const std::string where = fmt::format("{}: probs['{}']", path.string(), object);
    if (object.empty() || tasks.kind() != PyValue::Kind::kDict)
      throw InputError(
          fmt::format("{}: expected an object id mapping to a dict of tasks, found "
                      "{}: {}",
                      where, object_key.DebugString(), tasks.TypeName()));
    for (const auto& [task_key, probs] : tasks.Entries()) {
      const std::string task = task_key.kind() == PyValue::Kind::kStr ? task_key.AsString() : "";
      const std::string at = fmt::format("{}['{}']", where, task);
      std::vector<double> p;
      if (probs.kind() == PyValue::Kind::kNdArray) {
        p = probs.AsNdArray().ToDoubles();
      } else if (probs.kind() == PyValue::Kind::kList || probs.kind() == PyValue::Kind::kTuple) {
        for (const PyValue& x : probs.Items()) p.push_back(x.AsDouble());
      } else {
        throw InputError(
            fmt::format("{}: expected a list of probabilities, found {}", at, probs.TypeName()));
      }
      const auto ids = split_ids.find({object, task});
      if (ids == split_ids.end())
        throw InputError(fmt::format("{}: the split file {} has no line for ({}, {})", at,
                                     options.split.string(), object, task));
      if (ids->second.size() != p.size())
        throw InputError(
            fmt::format("{}: {} probabilities, but the split file {} has {} lines for ({}, {})", at,
                        p.size(), options.split.string(), ids->second.size(), object, task));
      for (size_t k = 0; k < p.size(); ++k) {
        if (!std::isfinite(p[k]))
          throw InputError(fmt::format("{}[{}]: expected a probability, found {}", at, k, p[k]));
        ImportedGrasp grasp;
        grasp.line = static_cast<int>(k);
        grasp.object = object;
        grasp.task = task;
        grasp.hand = options.hand;
        grasp.grasp_id = ids->second[k];
        grasp.score = p[k];
        result.grasps.push_back(std::move(grasp));
      }
    }
  }
  return result;
}

}  // namespace

Eigen::Matrix3d RotationFromTwoColumns(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  auto unit = [](const Eigen::Vector3d& v) -> Eigen::Vector3d {
    return v / std::max(v.norm(), 1e-8);
  };
  const Eigen::Vector3d x0 = unit(a), y0 = unit(b);
  const Eigen::Vector3d middle = unit(x0 + y0), across = unit(x0 - y0);
  const Eigen::Vector3d x = unit(middle + across), y = unit(middle - across);
  Eigen::Matrix3d R;
  R << x, y, unit(x.cross(y));
  return R;
}

const std::vector<GraspFormat>& GraspFormats() {
  static const std::vector<GraspFormat> kFormats = {
      {"dexgys",
       "DexGYS raw_results.json / matched_results.json (Shadow; needs --objects for the "
       "bounding-box centres)",
       ReadDexGys},
      {"dexdiffuser", "DexDiffuser res_diffuser.pkl (Allegro)", ReadDexDiffuser},
      {"unidexgrasp", "UniDexGrasp grasp dataset .npz, a file or a folder (Shadow)",
       ReadUniDexGrasp},
      {"dexgraspnet", "DexGraspNet records dataset/<code>.npy, any hand", ReadDexGraspNet},
      {"graspmolmo", "GraspMolmo TaskGrasp evaluation JSON (a candidate per object-view-task)",
       ReadGraspMolmo},
      {"gcngrasp", "GCNGrasp / GraspGPT / FoundationGrasp results2_ap/results.pkl (needs --split)",
       ReadGcnGrasp},
  };
  return kFormats;
}

const GraspFormat& FindGraspFormat(const std::string& name) {
  std::vector<std::string> names;
  for (const GraspFormat& format : GraspFormats()) {
    if (format.name == name) return format;
    names.push_back(format.name);
  }
  throw InputError(
      fmt::format("unknown grasp format '{}': expected one of {}", name, fmt::join(names, ", ")));
}

}  // namespace gd::assets
