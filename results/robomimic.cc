#include "results/robomimic.h"

#include <fmt/format.h>
#include <hdf5.h>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <set>
#include <system_error>
#include <utility>

#include "results/error.h"

namespace gd::results {
namespace {

using Json = nlohmann::json;

// An HDF5 identifier released when the handle dies, on every path.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Handle(Handle&& other) noexcept
      : id_(std::exchange(other.id_, H5I_INVALID_HID)), closer_(other.closer_) {}
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      Close();
      id_ = std::exchange(other.id_, H5I_INVALID_HID);
      closer_ = other.closer_;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { Close(); }

  hid_t get() const { return id_; }
  // Releases the identifier now; false when HDF5 reports a failure (for the
  // file, whose close writes what is still cached).
  bool Close() {
    if (id_ < 0) return true;
    const herr_t status = closer_(id_);
    id_ = H5I_INVALID_HID;
    return status >= 0;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

// Turns off HDF5's printing of its error stack to stderr while a writer call
// runs (the failure becomes a ResultsError instead), then restores what the
// process had. Per call, not once: a thread-safe libhdf5 keeps the setting per thread.
class QuietErrors {
 public:
  QuietErrors() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

size_t ElementSize(Hdf5Array::Type type) {
  switch (type) {
    case Hdf5Array::Type::kUint8:
      return 1;
    case Hdf5Array::Type::kFloat32:
      return 4;
    case Hdf5Array::Type::kFloat64:
    case Hdf5Array::Type::kInt64:
      return 8;
  }
  return 0;
}

const char* TypeName(Hdf5Array::Type type) {
  switch (type) {
    case Hdf5Array::Type::kUint8:
      return "uint8";
    case Hdf5Array::Type::kFloat32:
      return "float32";
    case Hdf5Array::Type::kFloat64:
      return "float64";
    case Hdf5Array::Type::kInt64:
      return "int64";
  }
  return "?";
}

// The type in the file: little-endian, as h5py and NumPy expect on x86 and ARM.
hid_t FileType(Hdf5Array::Type type) {
  switch (type) {
    case Hdf5Array::Type::kUint8:
      return H5T_STD_U8LE;
    case Hdf5Array::Type::kFloat32:
      return H5T_IEEE_F32LE;
    case Hdf5Array::Type::kFloat64:
      return H5T_IEEE_F64LE;
    case Hdf5Array::Type::kInt64:
      return H5T_STD_I64LE;
  }
  return H5I_INVALID_HID;
}

hid_t MemoryType(Hdf5Array::Type type) {
  switch (type) {
    case Hdf5Array::Type::kUint8:
      return H5T_NATIVE_UINT8;
    case Hdf5Array::Type::kFloat32:
      return H5T_NATIVE_FLOAT;
    case Hdf5Array::Type::kFloat64:
      return H5T_NATIVE_DOUBLE;
    case Hdf5Array::Type::kInt64:
      return H5T_NATIVE_INT64;
  }
  return H5I_INVALID_HID;
}

std::string ShapeText(const std::vector<size_t>& shape) {
  return shape.empty() ? "()" : fmt::format("{}", fmt::join(shape, "×"));
}

// The number of elements of `shape`, or false when it overflows size_t.
bool ElementCount(const std::vector<size_t>& shape, size_t* count) {
  size_t n = 1;
  for (size_t d : shape) {
    if (__builtin_mul_overflow(n, d, &n)) return false;
  }
  *count = n;
  return true;
}

template <typename T>
Hdf5Array Make(Hdf5Array::Type type, std::vector<size_t> shape, const std::vector<T>& values) {
  size_t count = 0;
  if (!ElementCount(shape, &count) || count != values.size()) {
    throw ResultsError(
        fmt::format("Hdf5Array: {} values for shape {}", values.size(), ShapeText(shape)));
  }
  Hdf5Array array;
  array.type = type;
  array.shape = std::move(shape);
  array.bytes.resize(values.size() * sizeof(T));
  if (!values.empty()) std::memcpy(array.bytes.data(), values.data(), array.bytes.size());
  return array;
}

// A name HDF5 takes as one link: not empty, no '/' (a path separator), not ".".
bool IsLinkName(const std::string& name) {
  return !name.empty() && name != "." && name.find('/') == std::string::npos &&
         name.find('\0') == std::string::npos;
}

// The most specific message on HDF5's error stack (the innermost entry), e.g.
// "unable to open file: ... errno = 2, error message = 'No such file or directory'".
std::string Hdf5Reason() {
  std::string reason;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* error, void* out) -> herr_t {
        if (n == 0 && error->desc != nullptr) *static_cast<std::string*>(out) = error->desc;
        return 0;
      },
      &reason);
  H5Eclear2(H5E_DEFAULT);
  return reason;
}

}  // namespace

Hdf5Array Hdf5Array::Float64(std::vector<size_t> shape, const std::vector<double>& values) {
  return Make(Type::kFloat64, std::move(shape), values);
}
Hdf5Array Hdf5Array::Float32(std::vector<size_t> shape, const std::vector<float>& values) {
  return Make(Type::kFloat32, std::move(shape), values);
}
Hdf5Array Hdf5Array::Uint8(std::vector<size_t> shape, const std::vector<uint8_t>& values) {
  return Make(Type::kUint8, std::move(shape), values);
}
Hdf5Array Hdf5Array::Int64(std::vector<size_t> shape, const std::vector<int64_t>& values) {
  return Make(Type::kInt64, std::move(shape), values);
}

struct RobomimicWriter::Impl {
  std::string file;  // the path, for messages
  Handle file_id;    // declared before `data` so that `data` closes first
  Handle data;

  // "FILE: OBJECT: WHAT (HDF5's reason)".
  [[noreturn]] void Fail(const std::string& object, const std::string& what) const {
    const std::string reason = Hdf5Reason();
    std::string message = object.empty() ? fmt::format("{}: {}", file, what)
                                         : fmt::format("{}: {}: {}", file, object, what);
    if (!reason.empty()) message += fmt::format(" ({})", reason);
    throw ResultsError(message);
  }
  [[noreturn]] void Refuse(const std::string& object, const std::string& what) const {
    throw ResultsError(fmt::format("{}: {}: {}", file, object, what));
  }
  Handle Check(hid_t id, Handle::Closer closer, const std::string& object,
               const std::string& what) const {
    if (id < 0) Fail(object, what);
    return Handle(id, closer);
  }
  void Check(herr_t status, const std::string& object, const std::string& what) const {
    if (status < 0) Fail(object, what);
  }

  Handle CreateGroup(hid_t parent, const std::string& name, const std::string& object) const {
    return Check(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                 object, "cannot create group");
  }

  void WriteScalarAttribute(hid_t loc, const std::string& name, hid_t file_type, hid_t memory_type,
                            const void* value, const std::string& object) const {
    Handle space = Check(H5Screate(H5S_SCALAR), H5Sclose, object, "cannot create dataspace");
    Handle attribute =
        Check(H5Acreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
              H5Aclose, object, "cannot create attribute " + name);
    Check(H5Awrite(attribute.get(), memory_type, value), object, "cannot write attribute " + name);
  }
  void WriteStringAttribute(hid_t loc, const std::string& name, const std::string& value,
                            const std::string& object) const {
    // Variable-length: h5py returns str, and the text lives in the global heap,
    // so an MJCF model of any size fits (an object header holds 64 KiB at most).
    Handle type = Check(H5Tcopy(H5T_C_S1), H5Tclose, object, "cannot create string type");
    Check(H5Tset_size(type.get(), H5T_VARIABLE), object, "cannot create string type");
    Check(H5Tset_cset(type.get(), H5T_CSET_UTF8), object, "cannot create string type");
    const char* text = value.c_str();
    WriteScalarAttribute(loc, name, type.get(), type.get(), &text, object);
  }
  void WriteInt64Attribute(hid_t loc, const std::string& name, int64_t value,
                           const std::string& object) const {
    WriteScalarAttribute(loc, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &value, object);
  }
  void WriteFloat64Attribute(hid_t loc, const std::string& name, double value,
                             const std::string& object) const {
    WriteScalarAttribute(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value, object);
  }
  void WriteJsonAttribute(hid_t loc, const std::string& name, const Json& value,
                          const std::string& object) const {
    if (value.is_boolean()) {
      WriteInt64Attribute(loc, name, value.get<bool>() ? 1 : 0, object);
    } else if (value.is_number_integer()) {
      WriteInt64Attribute(loc, name, value.get<int64_t>(), object);
    } else if (value.is_number()) {
      WriteFloat64Attribute(loc, name, value.get<double>(), object);
    } else if (value.is_string()) {
      WriteStringAttribute(loc, name, value.get<std::string>(), object);
    } else {
      WriteStringAttribute(loc, name, Dump(value, object, name), object);
    }
  }

  // JSON text, or a ResultsError for a string that is not UTF-8.
  std::string Dump(const Json& value, const std::string& object, const std::string& name) const {
    try {
      return value.dump();
    } catch (const Json::exception& e) {
      Refuse(object, fmt::format("attribute {}: {}", name, e.what()));
    }
  }

  // Refuses attributes that cannot be written as scalars, before anything is.
  void CheckAttributes(const Json& attributes, const std::set<std::string>& reserved,
                       const std::string& object) const {
    if (!attributes.is_object()) Refuse(object, "attributes must be a JSON object");
    for (const auto& [name, value] : attributes.items()) {
      if (name.empty() || name.find('\0') != std::string::npos) {
        Refuse(object, fmt::format("attribute name '{}' is empty or holds a NUL", name));
      }
      if (reserved.count(name) != 0) {
        Refuse(object, fmt::format("attribute {} is written by the writer itself", name));
      }
      if (value.is_null()) Refuse(object, fmt::format("attribute {} is null", name));
      if (value.is_string() &&
          value.get_ref<const std::string&>().find('\0') != std::string::npos) {
        Refuse(object, fmt::format("attribute {} holds a NUL character", name));
      }
      if (value.is_structured()) Dump(value, object, name);
    }
  }

  void WriteArray(hid_t parent, const std::string& name, const Hdf5Array& array,
                  const std::string& object) const {
    const std::vector<hsize_t> dims(array.shape.begin(), array.shape.end());
    const int rank = static_cast<int>(dims.size());
    Handle space = Check(H5Screate_simple(rank, dims.data(), nullptr), H5Sclose, object,
                         "cannot create dataspace");
    Handle properties =
        Check(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, object, "cannot create dataset properties");
    const bool image = array.type == Hdf5Array::Type::kUint8 && rank >= 3 &&
                       std::all_of(dims.begin(), dims.end(), [](hsize_t d) { return d > 0; });
    if (image) {
      std::vector<hsize_t> chunk = dims;
      chunk[0] = 1;
      Check(H5Pset_chunk(properties.get(), rank, chunk.data()), object, "cannot set chunking");
      Check(H5Pset_deflate(properties.get(), 4), object, "cannot set gzip compression");
    }
    Handle dataset = Check(H5Dcreate2(parent, name.c_str(), FileType(array.type), space.get(),
                                      H5P_DEFAULT, properties.get(), H5P_DEFAULT),
                           H5Dclose, object, "cannot create dataset");
    if (!array.bytes.empty()) {
      Check(H5Dwrite(dataset.get(), MemoryType(array.type), H5S_ALL, H5S_ALL, H5P_DEFAULT,
                     array.bytes.data()),
            object, "cannot write dataset");
    }
  }

  // A 1-D dataset of fixed-length, NUL-padded ASCII strings (h5py: an array of bytes).
  void WriteNames(hid_t parent, const std::string& name, const std::vector<std::string>& names,
                  const std::string& object) const {
    size_t width = 1;  // HDF5 refuses a zero-size string type
    for (const std::string& n : names) width = std::max(width, n.size());
    std::string buffer(names.size() * width, '\0');
    for (size_t i = 0; i < names.size(); ++i) names[i].copy(buffer.data() + i * width, width);
    Handle type = Check(H5Tcopy(H5T_C_S1), H5Tclose, object, "cannot create string type");
    Check(H5Tset_size(type.get(), width), object, "cannot create string type");
    Check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), object, "cannot create string type");
    const hsize_t count = names.size();
    Handle space =
        Check(H5Screate_simple(1, &count, nullptr), H5Sclose, object, "cannot create dataspace");
    Handle dataset = Check(H5Dcreate2(parent, name.c_str(), type.get(), space.get(), H5P_DEFAULT,
                                      H5P_DEFAULT, H5P_DEFAULT),
                           H5Dclose, object, "cannot create dataset");
    if (count > 0) {
      Check(H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()),
            object, "cannot write dataset");
    }
  }

  // Refuses an array whose first dimension is not `samples` or whose bytes do
  // not fill its shape; `object` names it in the message.
  void CheckArray(const Hdf5Array& array, size_t samples, const std::string& object) const {
    if (array.shape.empty()) Refuse(object, "has no shape (rank 0); shape[0] is the sample");
    if (array.shape[0] != samples) {
      Refuse(object, fmt::format("{} samples (shape {}), actions has {}", array.shape[0],
                                 ShapeText(array.shape), samples));
    }
    size_t count = 0;
    if (!ElementCount(array.shape, &count) || count > SIZE_MAX / ElementSize(array.type) ||
        count * ElementSize(array.type) != array.bytes.size()) {
      Refuse(object, fmt::format("{} bytes, but shape {} of {} needs {}", array.bytes.size(),
                                 ShapeText(array.shape), TypeName(array.type),
                                 count * ElementSize(array.type)));
    }
  }
  void CheckRank(const Hdf5Array& array, size_t rank, const std::string& object,
                 const std::string& meaning) const {
    if (array.shape.size() != rank) {
      Refuse(object, fmt::format("shape {}, expected {}", ShapeText(array.shape), meaning));
    }
  }
  void CheckType(const Hdf5Array& array, std::initializer_list<Hdf5Array::Type> types,
                 const std::string& object, const std::string& expected) const {
    if (std::find(types.begin(), types.end(), array.type) == types.end()) {
      Refuse(object, fmt::format("{}, expected {}", TypeName(array.type), expected));
    }
  }

  // `observations` (obs or next_obs, named by `prefix`) against `other`, whose
  // keys they must share: robomimic loads next_obs/<key> for each obs key.
  void CheckObservations(const std::map<std::string, Hdf5Array>& observations,
                         const std::map<std::string, Hdf5Array>& other, size_t samples,
                         const std::string& prefix, const std::string& other_name) const {
    for (const auto& [key, array] : observations) {
      const std::string object = prefix + "/" + key;
      if (!IsLinkName(key)) Refuse(object, "not a valid key (empty, '.', or holds '/' or NUL)");
      if (other.count(key) == 0) {
        Refuse(object, fmt::format("has no counterpart in {}: obs and next_obs need the same keys",
                                   other_name));
      }
      CheckArray(array, samples, object);
    }
  }

  void CheckDemo(const RobomimicDemo& demo, const std::string& group) const {
    using Type = Hdf5Array::Type;
    if (demo.actions.shape.empty() || demo.actions.shape[0] == 0) {
      Refuse(group + "/actions", "no samples: a demo needs num_samples > 0");
    }
    const size_t samples = demo.actions.shape[0];
    struct Fixed {
      const char* name;
      const Hdf5Array& array;
      size_t rank;
      const char* shape;
    };
    for (const Fixed& f :
         {Fixed{"actions", demo.actions, 2, "N×A"}, Fixed{"rewards", demo.rewards, 1, "N"},
          Fixed{"dones", demo.dones, 1, "N"}, Fixed{"states", demo.states, 2, "N×S"}}) {
      const std::string object = group + "/" + f.name;
      CheckArray(f.array, samples, object);
      CheckRank(f.array, f.rank, object, f.shape);
      if (&f.array == &demo.dones) {
        CheckType(f.array, {Type::kInt64, Type::kUint8}, object, "int64 or uint8");
      } else {
        CheckType(f.array, {Type::kFloat64, Type::kFloat32}, object, "float64 or float32");
      }
    }
    CheckObservations(demo.obs, demo.next_obs, samples, group + "/obs", "next_obs");
    CheckObservations(demo.next_obs, demo.obs, samples, group + "/next_obs", "obs");
    if (demo.model_file.find('\0') != std::string::npos) {
      Refuse(group, "model_file holds a NUL character");
    }
    CheckAttributes(demo.attributes, {"num_samples", "model_file"}, group);
  }

  void WriteDemo(const RobomimicDemo& demo, const std::string& name) const {
    const std::string group_name = "data/" + name;
    Handle group = CreateGroup(data.get(), name, group_name);
    WriteInt64Attribute(group.get(), "num_samples", static_cast<int64_t>(demo.actions.shape[0]),
                        group_name);
    if (!demo.model_file.empty()) {
      WriteStringAttribute(group.get(), "model_file", demo.model_file, group_name);
    }
    for (const auto& [key, value] : demo.attributes.items()) {
      WriteJsonAttribute(group.get(), key, value, group_name);
    }
    WriteArray(group.get(), "actions", demo.actions, group_name + "/actions");
    WriteArray(group.get(), "rewards", demo.rewards, group_name + "/rewards");
    WriteArray(group.get(), "dones", demo.dones, group_name + "/dones");
    WriteArray(group.get(), "states", demo.states, group_name + "/states");
    for (const auto& [kind, observations] :
         {std::pair{"obs", &demo.obs}, std::pair{"next_obs", &demo.next_obs}}) {
      const std::string obs_name = group_name + "/" + kind;
      Handle obs_group = CreateGroup(group.get(), kind, obs_name);
      for (const auto& [key, array] : *observations) {
        WriteArray(obs_group.get(), key, array, obs_name + "/" + key);
      }
    }
  }
};

RobomimicWriter::RobomimicWriter(const std::filesystem::path& path, const Json& env_args,
                                 const Json& data_attributes)
    : impl_(std::make_unique<Impl>()), path_(path) {
  QuietErrors quiet;
  impl_->file = path.string();
  impl_->CheckAttributes(data_attributes, {"total", "env_args"}, "data");
  const std::string env_text = impl_->Dump(env_args, "data", "env_args");
  impl_->file_id =
      impl_->Check(H5Fcreate(impl_->file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                   H5Fclose, "", "cannot create file");
  impl_->data = impl_->CreateGroup(impl_->file_id.get(), "data", "data");
  impl_->WriteStringAttribute(impl_->data.get(), "env_args", env_text, "data");
  for (const auto& [name, value] : data_attributes.items()) {
    impl_->WriteJsonAttribute(impl_->data.get(), name, value, "data");
  }
}

RobomimicWriter::~RobomimicWriter() {
  if (impl_ == nullptr) return;
  QuietErrors quiet;
  impl_.reset();  // the handles close, `data` before the file
}

void RobomimicWriter::AddDemo(const RobomimicDemo& demo) {
  if (impl_ == nullptr) {
    throw ResultsError(fmt::format("{}: AddDemo after Finish", path_.string()));
  }
  QuietErrors quiet;
  const std::string name = fmt::format("demo_{}", demos_);
  impl_->CheckDemo(demo, "data/" + name);
  try {
    impl_->WriteDemo(demo, name);
    impl_->Check(H5Fflush(impl_->file_id.get(), H5F_SCOPE_LOCAL), "", "cannot flush file");
  } catch (const ResultsError&) {
    // Unlink the half-written group, so the next demo takes its name and the
    // file holds only whole demos (best effort: the file may be what failed).
    H5Ldelete(impl_->data.get(), name.c_str(), H5P_DEFAULT);
    H5Eclear2(H5E_DEFAULT);
    throw;
  }
  ++demos_;
  total_samples_ += static_cast<int64_t>(demo.actions.shape[0]);
}

void RobomimicWriter::Finish(const std::map<std::string, std::vector<std::string>>& masks) {
  if (impl_ == nullptr) {
    throw ResultsError(fmt::format("{}: Finish after Finish", path_.string()));
  }
  QuietErrors quiet;
  for (const auto& [key, names] : masks) {
    const std::string object = "mask/" + key;
    if (!IsLinkName(key)) {
      impl_->Refuse(object, "not a valid filter key (empty, '.', or holds '/' or NUL)");
    }
    for (const std::string& name : names) {
      int index = -1;
      const char* digits = name.data() + std::min<size_t>(name.size(), 5);
      const std::errc error = std::from_chars(digits, name.data() + name.size(), index).ec;
      if (error != std::errc() || index < 0 || index >= demos_ ||
          name != fmt::format("demo_{}", index)) {
        impl_->Refuse(
            object, fmt::format("names {}, which is not a demo written ({} demos)", name, demos_));
      }
    }
  }
  // Masks first and `total` last: a file with `total` is whole.
  std::unique_ptr<Impl> impl = std::move(impl_);
  if (!masks.empty()) {
    Handle mask = impl->CreateGroup(impl->file_id.get(), "mask", "mask");
    for (const auto& [key, names] : masks) impl->WriteNames(mask.get(), key, names, "mask/" + key);
  }
  impl->WriteInt64Attribute(impl->data.get(), "total", total_samples_, "data");
  impl->data.Close();
  if (!impl->file_id.Close()) impl->Fail("", "cannot close file");
}

}  // namespace gd::results
