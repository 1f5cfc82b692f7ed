#pragma once
// Fixed-interval Rauch-Tung-Striebel smoother for the 15-state error-state filter (nav/eskf.hpp), for
// a recording processed offline (NavConfig::smoother "rts").
//
// Why: the forward filter at sample k knows only the samples up to k. In a swing the position drifts
// with the velocity error, and the zero-velocity update at the next stance corrects the velocity but
// only the part of the position that the covariance ties to it; the smoother carries each stance's
// information back through the swing, so the track between stances and its stride-to-stride steps are
// estimated with the samples on both sides.
//
// Error-state form with the filter's reset: node k holds the posterior nominal state x_k (after the
// updates at sample k, injected), the predicted nominal x_{k|k-1} before them, and the gain
//   C_k = P_{k|k} Phi_k' P_{k+1|k}^-1
// (P_{k+1|k} the prediction the filter really used, process noise and clipping inflation included).
// Backward, with the smoothed error e_N = 0 at the last node:
//   e_k = C_k (e_{k+1} + d_{k+1}),   d_{k+1} = x_{k+1} - x_{k+1|k}  (the correction injected at k+1),
// since the filter's own error estimate is zero after each reset, relative to x_k, and zero after each
// prediction, relative to x_{k+1|k}. The smoothed state is x_k + e_k (attitude: the rotation of e's
// attitude part left-multiplied, the convention of nav/ins.hpp). The attitude parts add to first order,
// as the filter's own linearisation does.
//
// Memory: one node per propagated sample, kBytesPerNode bytes (about 2 KB: C is 15 x 15 doubles),
// about 25 MB per minute at 200 Hz and 50 MB per minute at 400 Hz.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "memsnav/nav/ins.hpp"

namespace memsnav::nav::ins {

/// Nominal state without covariance (SI, frames of nav/ins.hpp).
struct NominalState {
  std::int64_t t_ns = 0;
  Eigen::Vector3d p_nb_n = Eigen::Vector3d::Zero();          ///< m
  Eigen::Vector3d v_nb_n = Eigen::Vector3d::Zero();          ///< m/s
  Eigen::Quaterniond q_nb = Eigen::Quaterniond::Identity();  ///< body -> navigation
  Eigen::Vector3d b_a = Eigen::Vector3d::Zero();             ///< m/s^2, body
  Eigen::Vector3d b_g = Eigen::Vector3d::Zero();             ///< rad/s, body
};

NominalState nominal_of(const InsState& x);
/// The error vector d with b = a + d (positions, velocities, biases subtracted; attitude: the rotation
/// vector of q_b q_a^-1, rad, in n).
ErrorVector state_difference(const NominalState& a, const NominalState& b);
/// a + d, the injection of nav/ins.hpp.
NominalState add_error(const NominalState& a, const ErrorVector& d);

class RtsSmoother {
 public:
  /// Approximate memory per node, bytes.
  static constexpr std::size_t kBytesPerNode = sizeof(ErrorCov) + 2 * sizeof(NominalState);

  /// Forget every node.
  void clear();
  /// The filter's state after the updates at the current sample (posterior). The first call starts
  /// the first node; later calls close the node opened by predicted(). Calling it twice for the same
  /// node replaces the earlier posterior (an update arrived in between, e.g. a position fix).
  void corrected(const InsState& x_post);
  /// The filter has propagated from the last posterior with the transition Phi; x_pred holds the
  /// predicted nominal state and the covariance it will update. Opens a node. Throws
  /// std::logic_error without a posterior before it, std::invalid_argument when x_pred.P is not
  /// positive definite.
  void predicted(const ErrorCov& Phi, const InsState& x_pred);
  /// Nodes so far (the first from corrected(), one per predicted()).
  std::size_t size() const { return post_.size() + (open_ ? 1 : 0); }
  bool empty() const { return size() == 0; }

  /// The smoothed states, one per node, in time order. x_last: the filter's state now, the posterior of
  /// the last node (the smoothed and filtered states agree there).
  std::vector<NominalState> smooth(const InsState& x_last) const;

 private:
  std::vector<NominalState> post_;  // posterior of each closed node
  std::vector<NominalState> pred_;  // predicted nominal of nodes 1.. (pred_[k] belongs to node k + 1)
  std::vector<ErrorCov> gain_;      // C_k, k = 0 .. nodes - 2
  ErrorCov P_post_ = ErrorCov::Zero();
  bool open_ = false;  // predicted() opened a node not closed yet
  bool have_post_ = false;
};

}  // namespace memsnav::nav::ins
