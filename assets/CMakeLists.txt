include(hands/embed.cmake)

# Debian's OpenCV module packages ship no CMake package (that comes with
# libopencv-dev, which pulls in every module), so the two modules the
# importers use are found by hand. SYSTEM: OpenCV 4.6's headers warn under
# C++20.
find_path(GD_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(GD_OPENCV_CORE opencv_core REQUIRED)
find_library(GD_OPENCV_IMGCODECS opencv_imgcodecs REQUIRED)
add_library(gd_opencv INTERFACE IMPORTED GLOBAL)
target_include_directories(gd_opencv SYSTEM INTERFACE ${GD_OPENCV_INCLUDE_DIR})
target_link_libraries(gd_opencv INTERFACE ${GD_OPENCV_IMGCODECS} ${GD_OPENCV_CORE})

gd_add_module(assets
  SOURCES ${GD_BUILTIN_HANDS_SOURCE}
  DEPS Eigen3::Eigen mujoco::mujoco
  PRIVATE_DEPS assimp::assimp urdfdom::urdfdom_model PkgConfig::TINYXML2 PkgConfig::LIBZIP
               nlohmann_json::nlohmann_json yaml-cpp fmt::fmt gd_opencv)
