#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace gd::results {

// Rollouts as a robomimic-style HDF5 dataset, the format robomimic's
// SequenceDataset and Diffusion Policy's robomimic loaders read
// (https://robomimic.github.io/docs/datasets/overview.html):
//
//   data/                      attrs: total (int64, samples over all demos),
//                                     env_args (JSON string), extra attributes
//     demo_<i>/                attrs: num_samples (int64), model_file (MJCF XML, optional)
//       actions   N×A          rewards N        dones N        states N×S
//       obs/<key>      N×...   one dataset per observation key
//       next_obs/<key> N×...   the observation after each step, same keys as obs
//   mask/<filter key>          1-D fixed-length byte strings: demo names ("demo_0", ...)
//
// String attributes are variable-length UTF-8 (h5py reads them as `str`); mask
// entries are fixed-length, NUL-padded (h5py reads bytes, which robomimic
// decodes). Units are the caller's: the writer stores the numbers as given.
//
// Note: robomimic's code reads the environment type from env_args["type"]
// (EnvUtils.get_env_type); its overview page calls it `env_type`. Pass "type".

// A row-major array whose first dimension is the sample (time step).
struct Hdf5Array {
  // The stored element type; the file keeps it (little-endian), so a reader
  // gets back uint8 images, float32 depth and float64 vectors as written.
  enum class Type { kUint8, kFloat32, kFloat64, kInt64 };
  Type type = Type::kFloat64;
  std::vector<size_t> shape;   // shape[0] = samples; rank >= 1
  std::vector<uint8_t> bytes;  // row-major, element size of `type`, native byte order

  // An array of `shape` holding `values` (row-major). Throws ResultsError
  // when values.size() is not the product of `shape`, so that a mistake is
  // caught where the array is made rather than when its demo is written.
  static Hdf5Array Float64(std::vector<size_t> shape, const std::vector<double>& values);
  static Hdf5Array Float32(std::vector<size_t> shape, const std::vector<float>& values);
  static Hdf5Array Uint8(std::vector<size_t> shape, const std::vector<uint8_t>& values);
  static Hdf5Array Int64(std::vector<size_t> shape, const std::vector<int64_t>& values);
};

// One demonstration (rollout) of N samples. Conventions robomimic expects:
// images N×H×W×3 uint8 (RGB), depth N×H×W×1 float32, vectors N×D float64;
// actions N×A and states N×S (the flattened simulator state, for replay) of
// float64 or float32, rewards N float, dones N int64 (or uint8), 1 at the last
// step of a finished episode.
struct RobomimicDemo {
  std::map<std::string, Hdf5Array> obs, next_obs;  // keys: no '/', not "." or ""
  Hdf5Array actions, rewards, dones, states;
  std::string model_file;  // "" : no attribute
  // Extra scalar attributes of the demo group: integers are stored as int64
  // (booleans as 0/1), other numbers as float64, strings as UTF-8, arrays and
  // objects as their JSON text. null is refused.
  nlohmann::json attributes = nlohmann::json::object();
};

// Streams demos into a file: each AddDemo writes its demo and keeps none of
// it, so 50 rollouts of images need one rollout's memory. Every HDF5 failure
// throws ResultsError naming the file and the object, e.g.
// "out.hdf5: data/demo_3/obs/agentview_image: cannot create dataset".
//
// Image arrays (uint8 of rank >= 3) are chunked one sample per chunk and
// gzip-compressed (level 4): rendered frames compress well and a loader reads
// one frame at a time. Everything else is contiguous, which is fastest to read whole.
//
// Thread-safety: one thread at a time per writer. Writers of different files
// may run on different threads: Debian's libhdf5 is built thread-safe, though
// it serialises every call behind one global lock.
class RobomimicWriter {
 public:
  // Creates (truncating) `path`; `env_args` becomes data's env_args attribute
  // (dumped JSON: {"env_name": ..., "type": int, "env_kwargs": {...}});
  // `data_attributes` are extra scalar attributes of `data` (e.g. camera
  // parameters as JSON strings or numbers; same rules as
  // RobomimicDemo::attributes; "total" and "env_args" are reserved).
  RobomimicWriter(const std::filesystem::path& path, const nlohmann::json& env_args,
                  const nlohmann::json& data_attributes = nlohmann::json::object());
  // Closes the file without throwing. Without Finish the file has no `total`
  // attribute, so readers see an unfinished dataset rather than a short one.
  ~RobomimicWriter();
  RobomimicWriter(const RobomimicWriter&) = delete;
  RobomimicWriter& operator=(const RobomimicWriter&) = delete;

  // Writes `demo` as data/demo_<demos()>. Validates before writing anything,
  // so a refused demo leaves no group behind and the next one takes its name:
  // N = actions.shape[0] > 0 (its num_samples); every array's shape[0] equals
  // N and its bytes match shape × element size; actions and states are rank 2,
  // rewards and dones rank 1; actions, rewards and states are float, dones
  // int64 or uint8; next_obs has obs's keys; attributes are as documented on
  // RobomimicDemo. Throws ResultsError naming the demo and key otherwise.
  // Flushes the file afterwards, so that the demos written survive a crash (in
  // a file without `total`).
  void AddDemo(const RobomimicDemo& demo);

  // Writes the masks (filter key -> demo names, e.g. "train", "valid"; each
  // name must be a demo written), then `total` (last, so that a file with
  // `total` is whole), and closes the file. Must be called. A mask naming a
  // missing demo throws ResultsError before anything is written, leaving
  // Finish to be called again; after a Finish that returned or failed in HDF5,
  // AddDemo and Finish throw ResultsError.
  void Finish(const std::map<std::string, std::vector<std::string>>& masks = {});

  // The demos written so far, and their samples (what `total` will be).
  int demos() const { return demos_; }
  int64_t total_samples() const { return total_samples_; }

 private:
  struct Impl;  // the open HDF5 handles; keeps hdf5.h out of this header
  std::unique_ptr<Impl> impl_;
  std::filesystem::path path_;
  int demos_ = 0;
  int64_t total_samples_ = 0;
};

}  // namespace gd::results
