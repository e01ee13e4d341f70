#include "benchmarks/synthetic/synthetic_grasp.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlopt.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <tuple>
#include <utility>

#include "assets/error.h"
#include "benchmarks/mini/portable_random.h"
#include "metrics/object_distance.h"

namespace gd::benchmarks::synthetic {
namespace {

using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kNumVariables = 22;  // wrist 6, thumb 4, 3 per finger
constexpr double kDipPerPip = 2.0 / 3.0;
constexpr double kOtherFingerWeight = 0.3;
constexpr double kPenetrationWeight = 100;
constexpr double kPosturalWeight = 1e-4;
// Capsule axis points for the penetration term, at most this many radii
// apart (a sphere chain that far apart undercuts the capsule by 8 % of r).
constexpr double kSampleSpacingRadii = 0.8;

const char* const kDigitNames[kNumDigits] = {"thumb", "index", "middle", "ring", "pinky"};

bool IsWrap(GraspType type) {
  return type == GraspType::kLargeDiameter || type == GraspType::kSmallDiameter ||
         type == GraspType::kMediumWrap;
}

// A convex piece as its face planes, for a signed distance that is exact
// inside and on the surface and a lower bound outside: the largest of the
// planes' distances and the distance to the bounding sphere.
class ConvexPiece {
 public:
  explicit ConvexPiece(const assets::TriangleMesh& mesh) {
    centre_ = mesh.vertices.rowwise().mean();
    radius_ = (mesh.vertices.colwise() - centre_).colwise().norm().maxCoeff();
    for (int f = 0; f < mesh.num_faces(); ++f) {
      const Vector3d a = mesh.vertices.col(mesh.faces(0, f));
      const Vector3d b = mesh.vertices.col(mesh.faces(1, f));
      const Vector3d c = mesh.vertices.col(mesh.faces(2, f));
      const Vector3d n = (b - a).cross(c - a);
      if (n.norm() < 1e-15) continue;
      const Vector3d unit = n.normalized();
      const double offset = unit.dot(a);
      const bool seen = std::any_of(normals_.begin(), normals_.end(),
                                    [&](const Vector3d& m) { return (m - unit).norm() < 1e-9; });
      if (seen) continue;
      normals_.push_back(unit);
      offsets_.push_back(offset);
    }
  }

  // Stops early once the value reaches `cutoff` (each plane can only raise it).
  double Distance(const Vector3d& p, double cutoff) const {
    double d = (p - centre_).norm() - radius_;
    if (d >= cutoff) return d;
    for (size_t i = 0; i < normals_.size(); ++i) {
      d = std::max(d, normals_[i].dot(p) - offsets_[i]);
      if (d >= cutoff) return d;
    }
    return d;
  }

 private:
  Vector3d centre_;
  double radius_ = 0;
  std::vector<Vector3d> normals_;
  std::vector<double> offsets_;
};

// The least piece distance, or `cutoff` when every piece is at least that far.
double UnionDistance(const std::vector<ConvexPiece>& pieces, const Vector3d& p,
                     double cutoff = kInf) {
  double best = cutoff;
  for (const ConvexPiece& piece : pieces) best = std::min(best, piece.Distance(p, best));
  return best;
}

struct PartFrame {
  Vector3d centroid;
  std::array<Vector3d, 3> axes;   // longest extent first
  std::array<double, 3> extents;  // m, along axes
};

PartFrame PrincipalAxes(const std::vector<const assets::TriangleMesh*>& pieces) {
  int n = 0;
  for (const auto* piece : pieces) n += piece->num_vertices();
  Eigen::Matrix3Xd points(3, n);
  int at = 0;
  for (const auto* piece : pieces) {
    points.middleCols(at, piece->num_vertices()) = piece->vertices;
    at += piece->num_vertices();
  }
  PartFrame frame;
  frame.centroid = points.rowwise().mean();
  const Eigen::Matrix3Xd centred = points.colwise() - frame.centroid;
  const Eigen::SelfAdjointEigenSolver<Matrix3d> solver(centred * centred.transpose());
  for (int i = 0; i < 3; ++i) {
    frame.axes[i] = solver.eigenvectors().col(2 - i);
    const Eigen::RowVectorXd along = frame.axes[i].transpose() * centred;
    frame.extents[i] = along.maxCoeff() - along.minCoeff();
  }
  return frame;
}

struct Target {
  std::vector<const assets::TriangleMesh*> part_pieces, other_pieces;
  std::vector<ConvexPiece> part, other, all;
  PartFrame frame;
};

Target Prepare(const SynthesisTarget& target) {
  if (target.piece_labels.size() != target.pieces_O.size()) {
    throw InputError(fmt::format("synthetic grasp: {} part labels for {} pieces",
                                 target.piece_labels.size(), target.pieces_O.size()));
  }
  Target prepared;
  for (size_t i = 0; i < target.pieces_O.size(); ++i) {
    const assets::TriangleMesh& piece = target.pieces_O[i];
    const bool on_part = target.piece_labels[i] == target.part;
    (on_part ? prepared.part_pieces : prepared.other_pieces).push_back(&piece);
    (on_part ? prepared.part : prepared.other).emplace_back(piece);
    prepared.all.emplace_back(piece);
  }
  for (const assets::TriangleMesh& obstacle : target.obstacles_O)
    prepared.all.emplace_back(obstacle);
  if (prepared.part_pieces.empty()) {
    throw InputError(
        fmt::format("synthetic grasp: no piece carries the task part \"{}\"", target.part));
  }
  prepared.frame = PrincipalAxes(prepared.part_pieces);
  return prepared;
}

GraspType TypeFor(const PartFrame& frame) {
  const auto& [l1, l2, l3] = frame.extents;
  if (l3 <= 0.006) return GraspType::kPrismatic2Finger;
  if (l1 >= 2.5 * l2 || l2 > 0.05) {
    if (l2 <= 0.025) return GraspType::kSmallDiameter;
    if (l2 <= 0.045) return GraspType::kMediumWrap;
    return GraspType::kLargeDiameter;
  }
  if (l1 <= 0.04) return GraspType::kTripod;
  return GraspType::kPrismatic2Finger;
}

// The type's starting posture: the preshape the optimiser also stays near.
HandJoints Preshape(GraspType type) {
  HandJoints q = HandJoints::Zero();
  const auto finger = [&](Digit digit, double abduction, double mcp, double pip) {
    q.segment<4>(JointIndex(digit, 0)) << abduction, mcp, pip, kDipPerPip * pip;
  };
  const double curl_mcp = type == GraspType::kSmallDiameter   ? 0.9
                          : type == GraspType::kMediumWrap    ? 0.7
                          : type == GraspType::kLargeDiameter ? 0.45
                                                              : 0.0;
  if (IsWrap(type)) {
    const double curl_pip = 1.3 * curl_mcp;
    q.segment<4>(0) << 0.35, 0.9, 0.3, 0.3;
    finger(Digit::kIndex, 0.05, curl_mcp, curl_pip);
    finger(Digit::kMiddle, 0.0, curl_mcp, curl_pip);
    finger(Digit::kRing, -0.05, curl_mcp, curl_pip);
    finger(Digit::kPinky, -0.1, curl_mcp, curl_pip);
  } else {
    const double pip = type == GraspType::kTripod ? 0.6 : 0.35;
    q.segment<4>(0) << 0.45, 1.05, 0.3, 0.25;
    finger(Digit::kIndex, 0.05, 0.6, pip);
    finger(Digit::kMiddle, -0.05, 0.6, pip);
    finger(Digit::kRing, -0.1, 1.2, 1.4);
    finger(Digit::kPinky, -0.15, 1.2, 1.4);
  }
  return q;
}

// The pre-grasp posture: the thumb and the finger flexions opened to
// `fraction` of the grasp's (a thumb left abducted out of the palm would reach
// most of the back-off distance toward the object), the finger spread kept.
HandJoints OpenHand(const SyntheticHand& hand, const HandJoints& q, double fraction) {
  HandJoints open = q;
  for (int d = 0; d < kNumDigits; ++d) {
    for (int k = d == 0 ? 0 : 1; k < 4; ++k) open[4 * d + k] *= fraction;
  }
  return hand.Clamp(open);
}

Isometry3d BackedOff(const Isometry3d& X_OW, double distance) {
  Isometry3d X_OW_back = X_OW;
  X_OW_back.translation() += distance * X_OW.linear().col(2);
  return X_OW_back;
}

// The least (plane) distance from the skin to the pieces, at most `cutoff`.
double FastSkinDistance(const HandShape& shape, const std::vector<ConvexPiece>& pieces,
                        double cutoff) {
  double best = cutoff;
  for (const Capsule& capsule : shape.capsules) {
    const double length = (capsule.p_end - capsule.p_start).norm();
    const int n = static_cast<int>(std::ceil(length / (kSampleSpacingRadii * capsule.radius))) + 1;
    for (int i = 0; i < n; ++i) {
      const Vector3d p =
          capsule.p_start + (static_cast<double>(i) / (n - 1)) * (capsule.p_end - capsule.p_start);
      best = std::min(best, UnionDistance(pieces, p, best + capsule.radius) - capsule.radius);
    }
  }
  return best;
}

Matrix3d Exp(const Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-15) return Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

// The rotation taking W's pair (u_W, v_W) onto O's pair (u_O, v_O): u exactly,
// v as near as its component orthogonal to u allows.
Matrix3d AlignPairs(const Vector3d& u_W, const Vector3d& v_W, const Vector3d& u_O,
                    const Vector3d& v_O) {
  const auto basis = [](const Vector3d& u, const Vector3d& v) {
    Matrix3d b;
    b.col(0) = u.normalized();
    b.col(1) = (v - v.dot(b.col(0)) * b.col(0)).normalized();
    b.col(2) = b.col(0).cross(b.col(1));
    return b;
  };
  return basis(u_O, v_O) * basis(u_W, v_W).transpose();
}

// One optimisation start: its frame and what the variables are relative to.
struct Start {
  Matrix3d R0;            // the wrist's starting orientation in O
  Vector3d p_O_target;    // where the contact centre goes
  Vector3d p_W_centre;    // the contact centre in W at the preshape
  std::vector<double> x;  // variables, kNumVariables
  double energy = kInf;
};

class Problem {
 public:
  Problem(const SyntheticHand& hand, const Target& target, GraspType type,
          const GraspOptions& options)
      : hand_(hand),
        target_(target),
        type_(type),
        options_(options),
        preshape_(Preshape(type)),
        required_(RequiredDigits(type)) {}

  const HandJoints& preshape() const { return preshape_; }
  int evaluations() const { return evaluations_; }

  HandJoints Joints(const double* x) const {
    HandJoints q = HandJoints::Zero();
    for (int k = 0; k < 4; ++k) q[k] = x[6 + k];
    for (int f = 1; f < kNumDigits; ++f) {
      const double* v = x + 10 + 3 * (f - 1);
      q.segment<4>(4 * f) << v[0], v[1], v[2], kDipPerPip * v[2];
    }
    return hand_.Clamp(q);
  }

  Isometry3d Wrist(const Start& start, const double* x) const {
    Isometry3d X_OW = Isometry3d::Identity();
    X_OW.linear() = Exp(Vector3d(x[3], x[4], x[5])) * start.R0;
    X_OW.translation() =
        start.p_O_target + Vector3d(x[0], x[1], x[2]) - X_OW.linear() * start.p_W_centre;
    return X_OW;
  }

  void Bounds(std::vector<double>* lower, std::vector<double>* upper) const {
    lower->assign(kNumVariables, 0);
    upper->assign(kNumVariables, 0);
    for (int i = 0; i < 3; ++i) {
      (*lower)[i] = -0.08, (*upper)[i] = 0.08;
      (*lower)[3 + i] = -1.2, (*upper)[3 + i] = 1.2;
    }
    for (int k = 0; k < 4; ++k) {
      (*lower)[6 + k] = hand_.lower_limits()[k];
      (*upper)[6 + k] = hand_.upper_limits()[k];
    }
    for (int f = 1; f < kNumDigits; ++f) {
      for (int k = 0; k < 3; ++k) {
        (*lower)[10 + 3 * (f - 1) + k] = hand_.lower_limits()[4 * f + k];
        (*upper)[10 + 3 * (f - 1) + k] = hand_.upper_limits()[4 * f + k];
      }
    }
  }

  std::vector<double> InitialVariables() const {
    std::vector<double> x(kNumVariables, 0.0);
    for (int k = 0; k < 4; ++k) x[6 + k] = preshape_[k];
    for (int f = 1; f < kNumDigits; ++f) {
      for (int k = 0; k < 3; ++k) x[10 + 3 * (f - 1) + k] = preshape_[4 * f + k];
    }
    return x;
  }

  double Energy(const Start& start, const double* x) {
    ++evaluations_;
    const HandJoints q = Joints(x);
    const HandShape shape = hand_.Pose(Wrist(start, x), q);
    double energy = 0;
    for (Digit digit : required_) {
      const Vector3d& pad = shape.pads[static_cast<int>(digit)];
      energy += Square(UnionDistance(target_.part, pad));
      if (!target_.other.empty()) {
        const double gap = UnionDistance(target_.other, pad, options_.other_part_clearance);
        energy += Square(std::max(0.0, options_.other_part_clearance - gap));
      }
    }
    if (IsWrap(type_)) {
      energy += Square(UnionDistance(target_.part, shape.palm));
      for (Digit digit : {Digit::kRing, Digit::kPinky}) {
        energy += kOtherFingerWeight *
                  Square(UnionDistance(target_.part, shape.pads[static_cast<int>(digit)]));
      }
    }
    for (const Capsule& capsule : shape.capsules) {
      const double length = (capsule.p_end - capsule.p_start).norm();
      const int n =
          static_cast<int>(std::ceil(length / (kSampleSpacingRadii * capsule.radius))) + 1;
      for (int i = 0; i < n; ++i) {
        const Vector3d p = capsule.p_start +
                           (static_cast<double>(i) / (n - 1)) * (capsule.p_end - capsule.p_start);
        const double depth = capsule.radius - UnionDistance(target_.all, p, capsule.radius);
        if (depth > 0) energy += kPenetrationWeight * depth * depth;
      }
    }
    energy += kPosturalWeight * (q - preshape_).squaredNorm();
    return energy;
  }

  // Runs BOBYQA from start.x for up to `evaluations`, updating start.
  void Minimise(Start* start, int evaluations) {
    std::vector<double> lower, upper;
    Bounds(&lower, &upper);
    std::unique_ptr<nlopt_opt_s, decltype(&nlopt_destroy)> opt(
        nlopt_create(NLOPT_LN_BOBYQA, kNumVariables), &nlopt_destroy);
    nlopt_set_lower_bounds(opt.get(), lower.data());
    nlopt_set_upper_bounds(opt.get(), upper.data());
    std::vector<double> step(kNumVariables, 0.15);
    for (int i = 0; i < 3; ++i) step[i] = 0.01;
    nlopt_set_initial_step(opt.get(), step.data());
    nlopt_set_maxeval(opt.get(), evaluations);
    nlopt_set_xtol_abs1(opt.get(), 1e-7);
    struct Data {
      Problem* problem;
      const Start* start;
    } data{this, start};
    nlopt_set_min_objective(
        opt.get(),
        [](unsigned, const double* x, double*, void* d) {
          auto* data = static_cast<Data*>(d);
          return data->problem->Energy(*data->start, x);
        },
        &data);
    for (int i = 0; i < kNumVariables; ++i) {
      start->x[i] = std::clamp(start->x[i], lower[i], upper[i]);
    }
    double energy = kInf;
    nlopt_optimize(opt.get(), start->x.data(), &energy);
    start->energy = Energy(*start, start->x.data());
  }

  // Moves the start's hand back to 25 cm against `approach_O` and then along
  // it in 2 mm steps until its skin comes within 1 mm of the object.
  void Advance(Start* start, const Vector3d& approach_O) const {
    const HandJoints q = Joints(start->x.data());
    for (double back = 0.25; back > 0; back -= 0.002) {
      for (int i = 0; i < 3; ++i) start->x[i] = -back * approach_O[i];
      const HandShape shape = hand_.Pose(Wrist(*start, start->x.data()), q);
      if (FastSkinDistance(shape, target_.all, 0.001) < 0.001) return;
    }
  }

  // How a start ended, by the plane distances (lower bounds, exact at
  // contact and inside).
  struct Assessment {
    bool blocked = false;  // the pre-grasp skin is nearer than min_pregrasp_clearance
    int misses = 0;        // required digits further than touch_distance
    bool penetrating = false;
  };
  Assessment Assess(const Start& start) const {
    const Isometry3d X_OW = Wrist(start, start.x.data());
    const HandJoints q = Joints(start.x.data());
    const HandShape shape = hand_.Pose(X_OW, q);
    Assessment assessment;
    for (Digit digit : required_) {
      const Capsule& distal = shape.capsules[TipKeypoint(digit) - 1];
      double best = kInf;
      for (int i = 0; i <= 8; ++i) {
        const Vector3d p = distal.p_start + (i / 8.0) * (distal.p_end - distal.p_start);
        best = std::min(best, UnionDistance(target_.part, p) - distal.radius);
      }
      if (best > options_.touch_distance) ++assessment.misses;
    }
    assessment.penetrating = FastSkinDistance(shape, target_.all, 0) < -options_.max_penetration;
    const HandShape pregrasp = hand_.Pose(BackedOff(X_OW, options_.pregrasp_distance),
                                          OpenHand(hand_, q, options_.open_fraction));
    assessment.blocked = FastSkinDistance(pregrasp, target_.all, options_.min_pregrasp_clearance) <
                         options_.min_pregrasp_clearance;
    return assessment;
  }

 private:
  static double Square(double v) { return v * v; }

  const SyntheticHand& hand_;
  const Target& target_;
  GraspType type_;
  const GraspOptions& options_;
  HandJoints preshape_;
  std::vector<Digit> required_;
  int evaluations_ = 0;
};

double Smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

}  // namespace

const char* ToString(GraspType type) {
  switch (type) {
    case GraspType::kLargeDiameter:
      return "large-diameter";
    case GraspType::kSmallDiameter:
      return "small-diameter";
    case GraspType::kMediumWrap:
      return "medium-wrap";
    case GraspType::kPrismatic2Finger:
      return "prismatic-2-finger";
    case GraspType::kTripod:
      return "tripod";
  }
  return "?";
}

const char* ToString(GraspStatus status) {
  switch (status) {
    case GraspStatus::kOk:
      return "ok";
    case GraspStatus::kMissedContact:
      return "missed-contact";
    case GraspStatus::kPenetrating:
      return "penetrating";
  }
  return "?";
}

GraspType ChooseGraspType(const SynthesisTarget& target) { return TypeFor(Prepare(target).frame); }

std::vector<Digit> RequiredDigits(GraspType) {
  // Every type here opposes the thumb to (at least) the index and middle
  // fingers; the wraps' ring and pinky and palm are pulled on too, softer.
  return {Digit::kThumb, Digit::kIndex, Digit::kMiddle};
}

SyntheticGrasp SynthesizeGrasp(const SyntheticHand& hand, const SynthesisTarget& target_in,
                               const GraspOptions& options) {
  if (options.num_approaches < 1 || options.num_refined < 1) {
    throw InputError("synthetic grasp: num_approaches and num_refined must be positive");
  }
  const Target target = Prepare(target_in);
  const PartFrame& frame = target.frame;
  const GraspType type = TypeFor(frame);
  Problem problem(hand, target, type, options);
  const std::vector<Digit> required = RequiredDigits(type);

  // The opposition axis e, and the hand vector mapped onto it.
  const Vector3d e = type == GraspType::kPrismatic2Finger ? frame.axes[2] : frame.axes[0];
  const HandShape preshape = hand.Pose(Isometry3d::Identity(), problem.preshape());
  Vector3d h_W = Vector3d::UnitY();
  Vector3d p_W_centre = Vector3d::Zero();
  for (Digit digit : required) p_W_centre += preshape.pads[static_cast<int>(digit)];
  if (IsWrap(type)) {
    p_W_centre = (p_W_centre + preshape.palm) / (required.size() + 1.0);
  } else {
    p_W_centre /= static_cast<double>(required.size());
    const Vector3d fingers = (preshape.pads[1] + preshape.pads[2]) / 2;
    h_W = fingers - preshape.pads[0];
    h_W.z() = 0;
  }

  // A hollow part (a ring of pieces) keeps its centroid for a wrap, the hand
  // advancing onto it from outside; a pinch goes for the piece nearest the
  // centroid.
  Vector3d p_O_target = frame.centroid;
  const bool hollow = UnionDistance(target.part, frame.centroid) > 0;
  if (hollow && !IsWrap(type)) {
    double best = kInf;
    for (const auto* piece : target.part_pieces) {
      const Vector3d c = piece->vertices.rowwise().mean();
      if ((c - frame.centroid).norm() < best) best = (c - frame.centroid).norm(), p_O_target = c;
    }
  }

  // Approaches around e, the first the most downward (or along +x when e is
  // vertical), turned by a seed-drawn fraction of a step.
  Vector3d a0 = -Vector3d::UnitZ() + Vector3d::UnitZ().dot(e) * e;
  if (a0.norm() < 0.3) a0 = Vector3d::UnitX() - Vector3d::UnitX().dot(e) * e;
  a0.normalize();
  const double jitter = 0.5 * PortableRandom(options.seed).Uniform();

  std::vector<Start> starts;
  for (int k = 0; k < options.num_approaches; ++k) {
    const double angle = 2 * std::numbers::pi * (k + jitter) / options.num_approaches;
    const Vector3d a = Eigen::AngleAxisd(angle, e) * a0;
    for (double side : {1.0, -1.0}) {
      Start start;
      start.R0 = AlignPairs(-Vector3d::UnitZ(), h_W, a, side * e);
      start.p_O_target = p_O_target;
      start.p_W_centre = p_W_centre;
      start.x = problem.InitialVariables();
      if (hollow && IsWrap(type)) problem.Advance(&start, a);
      starts.push_back(std::move(start));
    }
  }
  std::vector<bool> blocked;
  for (Start& start : starts) {
    problem.Minimise(&start, options.coarse_evaluations);
    blocked.push_back(problem.Assess(start).blocked);
  }
  std::vector<int> order(starts.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return std::pair(blocked[a], starts[a].energy) < std::pair(blocked[b], starts[b].energy);
  });
  const int refined = std::min<int>(options.num_refined, static_cast<int>(order.size()));
  int chosen = -1;
  std::tuple<bool, int, bool, double> chosen_key;
  for (int r = 0; r < refined; ++r) {
    Start& start = starts[order[r]];
    problem.Minimise(&start, options.fine_evaluations);
    const auto assessment = problem.Assess(start);
    const std::tuple key(assessment.blocked, assessment.misses, assessment.penetrating,
                         start.energy);
    if (chosen < 0 || key < chosen_key) chosen = order[r], chosen_key = key;
  }

  const Start& best = starts[chosen];
  SyntheticGrasp grasp;
  grasp.type = type;
  grasp.part = target_in.part;
  grasp.X_OW = problem.Wrist(best, best.x.data());
  grasp.q = problem.Joints(best.x.data());
  grasp.approach_O = -grasp.X_OW.linear().col(2);
  grasp.X_OW_pregrasp = BackedOff(grasp.X_OW, options.pregrasp_distance);
  grasp.q_pregrasp = OpenHand(hand, grasp.q, options.open_fraction);
  grasp.num_starts = static_cast<int>(starts.size());
  grasp.chosen_start = chosen;
  grasp.num_evaluations = problem.evaluations();

  // The report, with exact distances.
  const auto pieces = [](const std::vector<const assets::TriangleMesh*>& list) {
    std::vector<assets::TriangleMesh> out;
    for (const auto* piece : list) out.push_back(*piece);
    return out;
  };
  const metrics::ObjectDistance part_distance(pieces(target.part_pieces));
  const metrics::ObjectDistance all_distance(target_in.pieces_O);
  std::unique_ptr<metrics::ObjectDistance> other_distance;
  if (!target.other_pieces.empty()) {
    other_distance = std::make_unique<metrics::ObjectDistance>(pieces(target.other_pieces));
  }
  const HandShape shape = hand.Pose(grasp.X_OW, grasp.q);
  std::vector<std::string> misses;
  for (int d = 0; d < kNumDigits; ++d) {
    const Capsule& distal = shape.capsules[TipKeypoint(static_cast<Digit>(d)) - 1];
    DigitReport& report = grasp.digits[d];
    report.distance_to_part = CapsuleSignedDistance(distal, part_distance, 0.001);
    report.distance_to_other_parts =
        other_distance ? CapsuleSignedDistance(distal, *other_distance, 0.001) : kInf;
    report.required =
        std::find(required.begin(), required.end(), static_cast<Digit>(d)) != required.end();
    report.touches = report.distance_to_part <= options.touch_distance;
    if (report.required && !report.touches) {
      misses.push_back(fmt::format("{} {:.1f} mm", kDigitNames[d], 1e3 * report.distance_to_part));
    }
  }
  grasp.palm_distance_to_part = part_distance.SignedDistance(shape.palm);
  grasp.penetration = std::max(0.0, -SkinSignedDistance(shape, all_distance));
  grasp.pregrasp_clearance =
      SkinSignedDistance(hand.Pose(grasp.X_OW_pregrasp, grasp.q_pregrasp), all_distance);
  if (!misses.empty()) {
    grasp.status = GraspStatus::kMissedContact;
    grasp.reason = fmt::format("required digits off the {} ({:.1f} mm allowed): {}", target_in.part,
                               1e3 * options.touch_distance, fmt::join(misses, ", "));
  } else if (grasp.penetration > options.max_penetration) {
    grasp.status = GraspStatus::kPenetrating;
    grasp.reason = fmt::format("the skin sinks {:.1f} mm into the object ({:.1f} mm allowed)",
                               1e3 * grasp.penetration, 1e3 * options.max_penetration);
  } else {
    grasp.status = GraspStatus::kOk;
  }
  return grasp;
}

Vector3d PointAlongPath(const std::vector<Vector3d>& path, double s) {
  double length = 0;
  for (size_t k = 1; k < path.size(); ++k) length += (path[k] - path[k - 1]).norm();
  double left = s * length;
  for (size_t k = 1; k < path.size(); ++k) {
    const double leg = (path[k] - path[k - 1]).norm();
    if (left <= leg && leg > 0) return path[k - 1] + left / leg * (path[k] - path[k - 1]);
    left -= leg;
  }
  return path.back();
}

SyntheticTrajectory MakeTrajectory(const SyntheticHand& hand, const SyntheticGrasp& grasp,
                                   const TrajectoryOptions& options) {
  if (!(options.grasp_frame > 0 && options.grasp_frame < options.num_frames - 1)) {
    throw InputError(fmt::format("synthetic trajectory: grasp frame {} must lie inside (0, {})",
                                 options.grasp_frame, options.num_frames - 1));
  }
  SyntheticTrajectory trajectory;
  trajectory.grasp_frame = options.grasp_frame;
  std::vector<Vector3d> path = {Vector3d::Zero()};
  if (options.path_O.empty()) path.push_back(options.lift_height * Vector3d::UnitZ());
  path.insert(path.end(), options.path_O.begin(), options.path_O.end());
  for (int i = 0; i < options.num_frames; ++i) {
    TrajectoryFrame frame;
    frame.X_OW = grasp.X_OW;
    frame.q = grasp.q;
    if (i < options.grasp_frame) {
      const double s = static_cast<double>(i) / options.grasp_frame;
      frame.X_OW.translation() =
          grasp.X_OW_pregrasp.translation() +
          Smoothstep(s) * (grasp.X_OW.translation() - grasp.X_OW_pregrasp.translation());
      const double close = Smoothstep(2 * s - 1);
      frame.q = grasp.q_pregrasp + close * (grasp.q - grasp.q_pregrasp);
    } else if (i > options.grasp_frame) {
      const double s = static_cast<double>(i - options.grasp_frame) /
                       (options.num_frames - 1 - options.grasp_frame);
      frame.X_OM.translation() = PointAlongPath(path, Smoothstep(s));
      frame.X_OW = frame.X_OM * grasp.X_OW;
    }
    frame.keypoints_O = hand.ForwardKinematics(frame.X_OW, frame.q);
    trajectory.frames.push_back(std::move(frame));
  }
  return trajectory;
}

}  // namespace gd::benchmarks::synthetic
