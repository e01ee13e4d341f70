#include "results/robomimic.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "results/error.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using gd::results::Hdf5Array;
using gd::results::ResultsError;
using gd::results::RobomimicDemo;
using gd::results::RobomimicWriter;
using gd::testing::ScratchDir;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using Json = nlohmann::json;

constexpr char kImage[] = "agentview_image";
constexpr char kDepth[] = "agentview_depth";
constexpr char kEef[] = "robot0_eef_pos";
constexpr size_t kHeight = 8, kWidth = 6;

template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const ResultsError& e) {
    return e.what();
  }
  return "";
}

// A non-constant RGB pattern, different per frame (next_obs shows frame t + 1).
uint8_t Pixel(size_t t, size_t y, size_t x, size_t c) {
  return static_cast<uint8_t>((t * 7 + y * 13 + x * 5 + c * 50) % 256);
}

// A rollout of `n` steps; demo `d` makes its numbers distinct from the others'.
RobomimicDemo Demo(size_t n, int d) {
  RobomimicDemo demo;
  std::vector<uint8_t> image, next_image;
  std::vector<float> depth;
  std::vector<double> eef, next_eef, actions, rewards, states;
  std::vector<int64_t> dones;
  for (size_t t = 0; t < n; ++t) {
    for (size_t y = 0; y < kHeight; ++y) {
      for (size_t x = 0; x < kWidth; ++x) {
        for (size_t c = 0; c < 3; ++c) {
          image.push_back(Pixel(t, y, x, c));
          next_image.push_back(Pixel(t + 1, y, x, c));
        }
        depth.push_back(0.5f + 0.01f * static_cast<float>(y * kWidth + x + t));
      }
    }
    for (int i = 0; i < 3; ++i) {
      eef.push_back(d * 100 + t + 0.1 * i);
      next_eef.push_back(d * 100 + t + 1 + 0.1 * i);
    }
    for (int i = 0; i < 4; ++i) actions.push_back(d + 0.25 * i - 0.01 * t);
    rewards.push_back(t + 1 == n ? 1.0 : 0.0);
    dones.push_back(t + 1 == n ? 1 : 0);
    for (int i = 0; i < 10; ++i) states.push_back(d * 1000 + t * 10 + i);
  }
  demo.obs[kImage] = Hdf5Array::Uint8({n, kHeight, kWidth, 3}, image);
  demo.next_obs[kImage] = Hdf5Array::Uint8({n, kHeight, kWidth, 3}, next_image);
  demo.obs[kDepth] = demo.next_obs[kDepth] = Hdf5Array::Float32({n, kHeight, kWidth, 1}, depth);
  demo.obs[kEef] = Hdf5Array::Float64({n, 3}, eef);
  demo.next_obs[kEef] = Hdf5Array::Float64({n, 3}, next_eef);
  demo.actions = Hdf5Array::Float64({n, 4}, actions);
  demo.rewards = Hdf5Array::Float64({n}, rewards);
  demo.dones = Hdf5Array::Int64({n}, dones);
  demo.states = Hdf5Array::Float64({n, 10}, states);
  return demo;
}

const Json kEnvArgs = {{"env_name", "GraspDreamer-Shadow-Mug"},
                       {"type", 1},
                       {"env_kwargs", {{"control_freq", 20}, {"camera_names", {"agentview"}}}}};

// The reading side, with the C API itself rather than the writer's code.
class Reader {
 public:
  explicit Reader(const fs::path& path)
      : file_(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT)) {}
  ~Reader() {
    if (file_ >= 0) H5Fclose(file_);
  }
  bool ok() const { return file_ >= 0; }

  bool HasAttribute(const std::string& object, const std::string& name) const {
    return H5Aexists_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT) > 0;
  }
  int64_t Int64Attribute(const std::string& object, const std::string& name) const {
    const hid_t attribute =
        H5Aopen_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
    EXPECT_GE(attribute, 0) << object << " " << name;
    const hid_t type = H5Aget_type(attribute);
    EXPECT_EQ(H5Tget_class(type), H5T_INTEGER);
    EXPECT_EQ(H5Tget_size(type), 8u);
    int64_t value = -1;
    EXPECT_GE(H5Aread(attribute, H5T_NATIVE_INT64, &value), 0);
    H5Tclose(type);
    H5Aclose(attribute);
    return value;
  }
  // A variable-length UTF-8 string attribute (what h5py reads as str).
  std::string StringAttribute(const std::string& object, const std::string& name) const {
    const hid_t attribute =
        H5Aopen_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
    EXPECT_GE(attribute, 0) << object << " " << name;
    const hid_t stored = H5Aget_type(attribute);
    EXPECT_TRUE(H5Tis_variable_str(stored) > 0) << name;
    EXPECT_EQ(H5Tget_cset(stored), H5T_CSET_UTF8) << name;
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    H5Tset_cset(type, H5T_CSET_UTF8);
    char* text = nullptr;
    EXPECT_GE(H5Aread(attribute, type, &text), 0);
    std::string value = text != nullptr ? text : "";
    H5free_memory(text);
    H5Tclose(type);
    H5Tclose(stored);
    H5Aclose(attribute);
    return value;
  }
  std::vector<hsize_t> Shape(const std::string& path) const {
    const hid_t dataset = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
    EXPECT_GE(dataset, 0) << path;
    const hid_t space = H5Dget_space(dataset);
    std::vector<hsize_t> dims(H5Sget_simple_extent_ndims(space));
    H5Sget_simple_extent_dims(space, dims.data(), nullptr);
    H5Sclose(space);
    H5Dclose(dataset);
    return dims;
  }
  // The dataset's elements converted to T's memory type (`type`).
  template <typename T>
  std::vector<T> Read(const std::string& path, hid_t type, H5T_class_t stored_class) const {
    const hid_t dataset = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
    EXPECT_GE(dataset, 0) << path;
    const hid_t stored = H5Dget_type(dataset);
    EXPECT_EQ(H5Tget_class(stored), stored_class) << path;
    EXPECT_EQ(H5Tget_size(stored), sizeof(T)) << path;
    const hid_t space = H5Dget_space(dataset);
    std::vector<T> values(H5Sget_simple_extent_npoints(space));
    EXPECT_GE(H5Dread(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0) << path;
    H5Sclose(space);
    H5Tclose(stored);
    H5Dclose(dataset);
    return values;
  }
  std::vector<double> Doubles(const std::string& path) const {
    return Read<double>(path, H5T_NATIVE_DOUBLE, H5T_FLOAT);
  }
  // Whether the dataset is chunked one sample at a time and gzip-compressed.
  bool ChunkedWithGzip(const std::string& path) const {
    const hid_t dataset = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
    const hid_t properties = H5Dget_create_plist(dataset);
    bool gzip = H5Pget_layout(properties) == H5D_CHUNKED;
    if (gzip) {
      hsize_t chunk[8] = {};
      gzip = H5Pget_chunk(properties, 8, chunk) >= 1 && chunk[0] == 1 &&
             H5Pget_filter_by_id2(properties, H5Z_FILTER_DEFLATE, nullptr, nullptr, nullptr, 0,
                                  nullptr, nullptr) >= 0;
    }
    H5Pclose(properties);
    H5Dclose(dataset);
    return gzip;
  }
  // A 1-D dataset of fixed-length strings (robomimic's masks).
  std::vector<std::string> Names(const std::string& path) const {
    const hid_t dataset = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
    EXPECT_GE(dataset, 0) << path;
    const hid_t type = H5Dget_type(dataset);
    EXPECT_EQ(H5Tget_class(type), H5T_STRING);
    EXPECT_FALSE(H5Tis_variable_str(type) > 0) << path << " should be fixed-length";
    const size_t width = H5Tget_size(type);
    const hid_t space = H5Dget_space(dataset);
    const auto count = static_cast<size_t>(H5Sget_simple_extent_npoints(space));
    std::string buffer(count * width, '\0');
    EXPECT_GE(H5Dread(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()), 0);
    std::vector<std::string> names;
    for (size_t i = 0; i < count; ++i) {
      std::string name = buffer.substr(i * width, width);
      names.push_back(name.substr(0, name.find('\0')));
    }
    H5Sclose(space);
    H5Tclose(type);
    H5Dclose(dataset);
    return names;
  }

 private:
  hid_t file_;
};

// Three demos of 5, 3 and 7 steps, masks train/valid; demo_1 carries a model
// larger than an HDF5 object header (64 KiB) to show that it needs no special case.
fs::path WriteThree(const ScratchDir& dir, std::string* model = nullptr) {
  const fs::path path = dir.path() / "demos.hdf5";
  RobomimicWriter writer(path, kEnvArgs,
                         {{"camera_fovy", 45.0}, {"camera_names", Json::array({"agentview"})}});
  writer.AddDemo(Demo(5, 0));
  RobomimicDemo with_model = Demo(3, 1);
  with_model.model_file = "<mujoco model=\"grasp\">";
  while (with_model.model_file.size() < 100000) with_model.model_file += "<body name=\"b\"/>";
  with_model.model_file += "</mujoco>";
  with_model.attributes = {{"seed", 42}, {"object", "mug"}, {"success", true}};
  if (model != nullptr) *model = with_model.model_file;
  writer.AddDemo(with_model);
  writer.AddDemo(Demo(7, 2));
  EXPECT_EQ(writer.demos(), 3);
  EXPECT_EQ(writer.total_samples(), 15);
  writer.Finish({{"train", {"demo_0", "demo_1"}}, {"valid", {"demo_2"}}});
  return path;
}

TEST(RobomimicWriter, WritesDemosThatReadBackWithTheirLayout) {
  ScratchDir dir("robomimic");
  std::string model;
  const fs::path path = WriteThree(dir, &model);
  const Reader file(path);
  ASSERT_TRUE(file.ok());

  EXPECT_EQ(file.Int64Attribute("data", "total"), 15);
  EXPECT_EQ(Json::parse(file.StringAttribute("data", "env_args")), kEnvArgs);
  EXPECT_EQ(Json::parse(file.StringAttribute("data", "camera_names")), Json::array({"agentview"}));
  EXPECT_EQ(file.Doubles("data/demo_0/rewards").size(), 5u);  // a dataset, not the attribute

  const size_t lengths[] = {5, 3, 7};
  for (int d = 0; d < 3; ++d) {
    const std::string demo = "data/demo_" + std::to_string(d);
    const hsize_t n = lengths[d];
    EXPECT_EQ(file.Int64Attribute(demo, "num_samples"), static_cast<int64_t>(n));
    EXPECT_THAT(file.Shape(demo + "/actions"), ElementsAre(n, 4u));
    EXPECT_THAT(file.Shape(demo + "/rewards"), ElementsAre(n));
    EXPECT_THAT(file.Shape(demo + "/dones"), ElementsAre(n));
    EXPECT_THAT(file.Shape(demo + "/states"), ElementsAre(n, 10u));
    for (const std::string group : {"/obs/", "/next_obs/"}) {
      EXPECT_THAT(file.Shape(demo + group + kImage), ElementsAre(n, kHeight, kWidth, 3u));
      EXPECT_THAT(file.Shape(demo + group + kDepth), ElementsAre(n, kHeight, kWidth, 1u));
      EXPECT_THAT(file.Shape(demo + group + kEef), ElementsAre(n, 3u));
      EXPECT_TRUE(file.ChunkedWithGzip(demo + group + kImage));
      EXPECT_FALSE(file.ChunkedWithGzip(demo + group + kDepth));
    }
    const auto dones = file.Read<int64_t>(demo + "/dones", H5T_NATIVE_INT64, H5T_INTEGER);
    EXPECT_EQ(dones.back(), 1);
    EXPECT_EQ(dones.front(), 0);
    const auto states = file.Doubles(demo + "/states");
    EXPECT_EQ(states[1 * 10 + 2], d * 1000 + 12);  // t = 1, i = 2
    const auto actions = file.Doubles(demo + "/actions");
    EXPECT_DOUBLE_EQ(actions[2 * 4 + 3], d + 0.75 - 0.02);
  }
  EXPECT_FALSE(file.HasAttribute("data/demo_0", "model_file"));
  EXPECT_EQ(file.StringAttribute("data/demo_1", "model_file"), model);
  EXPECT_EQ(file.Int64Attribute("data/demo_1", "seed"), 42);
  EXPECT_EQ(file.Int64Attribute("data/demo_1", "success"), 1);
  EXPECT_EQ(file.StringAttribute("data/demo_1", "object"), "mug");

  const auto image =
      file.Read<uint8_t>("data/demo_2/obs/agentview_image", H5T_NATIVE_UINT8, H5T_INTEGER);
  ASSERT_EQ(image.size(), 7 * kHeight * kWidth * 3);
  const auto at = [](size_t t, size_t y, size_t x, size_t c) {
    return ((t * kHeight + y) * kWidth + x) * 3 + c;
  };
  EXPECT_EQ(image[at(4, 7, 5, 2)], Pixel(4, 7, 5, 2));
  EXPECT_EQ(image[at(0, 1, 2, 0)], Pixel(0, 1, 2, 0));
  const auto next =
      file.Read<uint8_t>("data/demo_2/next_obs/agentview_image", H5T_NATIVE_UINT8, H5T_INTEGER);
  EXPECT_EQ(next[at(3, 2, 1, 1)], Pixel(4, 2, 1, 1));
  const auto depth =
      file.Read<float>("data/demo_0/obs/agentview_depth", H5T_NATIVE_FLOAT, H5T_FLOAT);
  EXPECT_FLOAT_EQ(depth[1 * kHeight * kWidth + 2 * kWidth + 3],
                  0.5f + 0.01f * (2 * kWidth + 3 + 1));
  EXPECT_EQ(file.Doubles("data/demo_1/next_obs/robot0_eef_pos")[0], 101.0);

  EXPECT_THAT(file.Names("mask/train"), ElementsAre("demo_0", "demo_1"));
  EXPECT_THAT(file.Names("mask/valid"), ElementsAre("demo_2"));
}

// Runs the checker on `path`; its exit status, with what it printed in `output`.
int Check(const fs::path& path, const std::string& options, std::string* output) {
  const fs::path log = path.parent_path() / "check.log";
  const std::string command =
      std::string(gd::testing::kPython) + " " +
      (fs::path(GD_SOURCE_DIR) / "tests/results/robomimic_check.py").string() + " " +
      path.string() + " " + options + " > " + log.string() + " 2>&1";
  const int status = std::system(command.c_str());
  *output = gd::testing::ReadFile(log);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(RobomimicWriter, PassesTheRobomimicLayoutCheck) {
  if (std::system((std::string(gd::testing::kPython) + " -c 'import h5py' 2>/dev/null").c_str()) !=
      0) {
    GTEST_SKIP() << "needs /usr/bin/python3 with h5py (Debian's python3-h5py, scripts/setup.sh)";
  }
  ScratchDir dir("robomimic");
  const fs::path path = WriteThree(dir);
  std::string output;
  EXPECT_EQ(
      Check(path, fmt::format("--demos 3 --image-key {} --depth-key {}", kImage, kDepth), &output),
      0)
      << output;
  EXPECT_THAT(output, HasSubstr("3 demos, 15 samples"));

  // The checker does fail: a wrong demo count, and a file whose writer never finished.
  EXPECT_EQ(Check(path, "--demos 4", &output), 1) << output;
  EXPECT_THAT(output, HasSubstr("4 demos"));
  const fs::path unfinished = dir.path() / "unfinished.hdf5";
  {
    RobomimicWriter writer(unfinished, kEnvArgs);
    writer.AddDemo(Demo(2, 0));
  }
  EXPECT_EQ(Check(unfinished, "", &output), 1) << output;
  EXPECT_THAT(output, HasSubstr("total"));
}

TEST(RobomimicWriter, FileWithoutFinishHasNoTotal) {
  ScratchDir dir("robomimic");
  const fs::path path = dir.path() / "unfinished.hdf5";
  {
    RobomimicWriter writer(path, kEnvArgs);
    writer.AddDemo(Demo(4, 0));
  }
  const Reader file(path);
  ASSERT_TRUE(file.ok());
  EXPECT_FALSE(file.HasAttribute("data", "total"));
  EXPECT_EQ(file.Int64Attribute("data/demo_0", "num_samples"), 4);
}

TEST(RobomimicWriter, RefusesMismatchedSampleCount) {
  ScratchDir dir("robomimic");
  RobomimicWriter writer(dir.path() / "out.hdf5", kEnvArgs);
  writer.AddDemo(Demo(3, 0));
  RobomimicDemo demo = Demo(4, 1);
  demo.obs[kEef] = Hdf5Array::Float64({3, 3}, std::vector<double>(9, 0.0));
  const std::string error = ErrorOf([&] { writer.AddDemo(demo); });
  EXPECT_THAT(error, HasSubstr("out.hdf5: data/demo_1/obs/robot0_eef_pos: 3 samples"));
  EXPECT_THAT(error, HasSubstr("actions has 4"));
  EXPECT_EQ(writer.demos(), 1);  // refused whole: the next demo is still demo_1
  EXPECT_EQ(writer.total_samples(), 3);

  RobomimicDemo short_dones = Demo(4, 1);
  short_dones.dones = Hdf5Array::Int64({3}, {0, 0, 1});
  EXPECT_THAT(ErrorOf([&] { writer.AddDemo(short_dones); }), HasSubstr("data/demo_1/dones"));
  RobomimicDemo empty = Demo(1, 1);
  empty.actions = Hdf5Array::Float64({0, 4}, {});
  EXPECT_THAT(ErrorOf([&] { writer.AddDemo(empty); }),
              HasSubstr("data/demo_1/actions: no samples"));
  RobomimicDemo unpaired = Demo(2, 1);
  unpaired.next_obs.erase(kDepth);
  EXPECT_THAT(ErrorOf([&] { writer.AddDemo(unpaired); }),
              HasSubstr("data/demo_1/obs/agentview_depth: has no counterpart in next_obs"));
}

TEST(RobomimicWriter, RefusesBytesThatDoNotMatchTheShape) {
  ScratchDir dir("robomimic");
  RobomimicWriter writer(dir.path() / "out.hdf5", kEnvArgs);
  RobomimicDemo demo = Demo(3, 0);
  demo.next_obs[kImage].bytes.pop_back();
  EXPECT_THAT(ErrorOf([&] { writer.AddDemo(demo); }),
              HasSubstr("data/demo_0/next_obs/agentview_image: 431 bytes, but shape 3×8×6×3 of "
                        "uint8 needs 432"));
  EXPECT_THAT(ErrorOf([] {
                Hdf5Array::Float64({2, 3}, {1, 2, 3});
              }),
              HasSubstr("3 values for shape 2×3"));
}

TEST(RobomimicWriter, RefusesMaskNamingMissingDemo) {
  ScratchDir dir("robomimic");
  const fs::path path = dir.path() / "out.hdf5";
  RobomimicWriter writer(path, kEnvArgs);
  writer.AddDemo(Demo(2, 0));
  writer.AddDemo(Demo(2, 1));
  for (const std::string bad : {"demo_2", "demo_01", "demo_", "episode_0"}) {
    EXPECT_THAT(ErrorOf([&] {
                  writer.Finish({{"train", {"demo_0", bad}}});
                }),
                HasSubstr("out.hdf5: mask/train: names " + bad + ", which is not a demo"));
  }
  writer.Finish({{"train", {"demo_0", "demo_1"}}});  // a refused mask leaves Finish to retry
  EXPECT_THAT(ErrorOf([&] { writer.Finish(); }), HasSubstr("Finish after Finish"));
  const Reader file(path);
  EXPECT_EQ(file.Int64Attribute("data", "total"), 4);
}

TEST(RobomimicWriter, RefusesUnwritablePath) {
  ScratchDir dir("robomimic");
  const fs::path path = dir.path() / "missing" / "out.hdf5";
  const std::string error = ErrorOf([&] { RobomimicWriter writer(path, kEnvArgs); });
  EXPECT_THAT(error, HasSubstr(path.string() + ": cannot create file"));
  EXPECT_FALSE(fs::exists(path));
}

TEST(RobomimicWriter, RefusesReservedAndNullAttributes) {
  ScratchDir dir("robomimic");
  EXPECT_THAT(ErrorOf([&] {
                RobomimicWriter(dir.path() / "a.hdf5", kEnvArgs, {{"total", 3}});
              }),
              HasSubstr("data: attribute total is written by the writer itself"));
  RobomimicWriter writer(dir.path() / "b.hdf5", kEnvArgs);
  RobomimicDemo demo = Demo(2, 0);
  demo.attributes = {{"note", nullptr}};
  EXPECT_THAT(ErrorOf([&] { writer.AddDemo(demo); }),
              HasSubstr("data/demo_0: attribute note is null"));
}

}  // namespace
