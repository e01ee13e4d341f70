include(hands/embed.cmake)

gd_add_module(assets
  SOURCES ${GD_BUILTIN_HANDS_SOURCE}
  DEPS Eigen3::Eigen mujoco::mujoco
  PRIVATE_DEPS assimp::assimp urdfdom::urdfdom_model PkgConfig::TINYXML2 PkgConfig::LIBZIP
               nlohmann_json::nlohmann_json yaml-cpp fmt::fmt opencv::imgcodecs opencv::core)
