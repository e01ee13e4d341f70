// gdbench: the one command line of GraspDreamer Bench (see shared design).
// Exit codes: 0 success, 1 a failed run, 2 bad usage or input.

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "assets/error.h"
#include "benchmarks/mini/mini_suite.h"
#include "harness/inspect.h"

namespace {

constexpr int kExitFailedRun = 1;
constexpr int kExitBadInput = 2;

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"GraspDreamer Bench: simulation-first evaluation of functional robot grasping",
               "gdbench"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "gdbench 0.1.0");

  CLI::App* assets =
      app.add_subcommand("assets", "Read and check benchmark assets and hand models");
  assets->require_subcommand(1);

  CLI::App* inspect = assets->add_subcommand(
      "inspect",
      "Print what the readers make of a DexGraspNet tree, a mesh, a grasp file, or a hand");
  std::string inspect_path, inspect_hand;
  inspect->add_option("PATH", inspect_path,
                      "DexGraspNet-layout folder, mesh file (.obj/.stl/.ply) or .npy file");
  inspect->add_option("--hand", inspect_hand,
                      "A built-in hand (allegro, shadow, robotiq-2f85) or a URDF/MJCF file");
  gd::assets::HandLoadOptions hand_options;
  std::vector<std::string> search_paths;
  std::string asset_root;
  inspect->add_option("--search-path", search_paths,
                      "Folder to resolve package:// and relative mesh paths in (repeatable)");
  inspect->add_option("--asset-root", asset_root,
                      "Resolve an MJCF's mesh/texture files here instead of its meshdir");
  inspect->callback([&] {
    if (inspect_path.empty() && inspect_hand.empty())
      throw CLI::ValidationError("give PATH, --hand, or both");
  });

  CLI::App* make_mini = assets->add_subcommand(
      "make-mini",
      "Write the embedded mini suite's objects (DexGraspNet layout, with part labels)");
  std::string mini_dir;
  make_mini->add_option("DIR", mini_dir, "Output folder")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }

  try {
    if (inspect->parsed()) {
      if (!inspect_path.empty()) std::cout << gd::harness::InspectAssets(inspect_path);
      hand_options.search_paths.assign(search_paths.begin(), search_paths.end());
      hand_options.asset_root = asset_root;
      if (!inspect_hand.empty()) std::cout << gd::harness::InspectHand(inspect_hand, hand_options);
    } else if (make_mini->parsed()) {
      gd::benchmarks::WriteMiniSuite(mini_dir);
      std::cerr << fmt::format("wrote the mini suite to {}\n", mini_dir);
    }
  } catch (const gd::InputError& e) {
    std::cerr << "gdbench: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "gdbench: failed: " << e.what() << "\n";
    return kExitFailedRun;
  }
  return 0;
}
