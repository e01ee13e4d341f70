// The `mini-taskgrasp` benchmark: the mini suite's objects as a TaskGrasp
// tree (benchmarks/mini/mini_taskgrasp.h: clouds, 25 candidates each, task
// labels, t/o fold-0 splits, meshes), written into the run folder under
// inputs/ when no root is given, scored as `taskgrasp`.

#include "benchmarks/mini/mini_taskgrasp.h"

#include "harness/benchmarks/taskgrasp.h"
#include "harness/registry.h"

namespace gd::harness {
namespace {

class MiniTaskGraspBenchmark : public TaskGraspBenchmark {
 public:
  using TaskGraspBenchmark::TaskGraspBenchmark;

 protected:
  // The mini model in its own frame M: the scan's frame O is centred on the
  // cloud's mean, so M sits at a shift in it.
  std::optional<DemoModel> DemoModelOf(const BenchmarkObject& object) const override {
    DemoModel model{benchmarks::MiniObjectForTaskGraspName(object.code), {}, {}, {}};
    model.p_WM = object.pieces.at(0).vertices.col(0) - model.object.pieces.at(0).vertices.col(0);
    return model;
  }
};

const bool kRegistered = RegisterBenchmarkKind(
    {"mini-taskgrasp",
     "the mini suite's objects as a TaskGrasp tree (written under the run's inputs/), scored as "
     "taskgrasp",
     {UnitKind::kTask},
     kCandidateGrasps | kOracleObject | kObservation,
     /*needs_root=*/true,
     CheckTaskGraspSplit,
     [](const std::filesystem::path& inputs) {
       const std::filesystem::path root = inputs / "mini-taskgrasp";
       benchmarks::WriteMiniTaskGrasp(root);
       return root;
     },
     [](const BenchmarkSpec& spec) {
       return std::make_unique<const MiniTaskGraspBenchmark>(spec);
     }});

}  // namespace
}  // namespace gd::harness
