#include "memsnav/nav/rts_smoother.hpp"

#include <stdexcept>

#include <Eigen/Cholesky>

namespace memsnav::nav::ins {

NominalState nominal_of(const InsState& x) {
  return NominalState{x.t_ns, x.p_nb_n, x.v_nb_n, x.q_nb, x.b_a, x.b_g};
}

ErrorVector state_difference(const NominalState& a, const NominalState& b) {
  ErrorVector d;
  d.segment<3>(kPos) = b.p_nb_n - a.p_nb_n;
  d.segment<3>(kVel) = b.v_nb_n - a.v_nb_n;
  const Eigen::AngleAxisd aa(b.q_nb * a.q_nb.conjugate());
  // AngleAxis gives an angle in [0, pi]; the corrections here are small, so no wrap is needed.
  d.segment<3>(kAtt) = aa.angle() * aa.axis();
  d.segment<3>(kAccBias) = b.b_a - a.b_a;
  d.segment<3>(kGyroBias) = b.b_g - a.b_g;
  return d;
}

NominalState add_error(const NominalState& a, const ErrorVector& d) {
  NominalState s = a;
  s.p_nb_n += d.segment<3>(kPos);
  s.v_nb_n += d.segment<3>(kVel);
  s.q_nb = (rotation_vector_to_quaternion(d.segment<3>(kAtt)) * a.q_nb).normalized();
  s.b_a += d.segment<3>(kAccBias);
  s.b_g += d.segment<3>(kGyroBias);
  return s;
}

void RtsSmoother::clear() {
  post_.clear();
  pred_.clear();
  gain_.clear();
  open_ = have_post_ = false;
}

void RtsSmoother::corrected(const InsState& x_post) {
  if (open_ || post_.empty())
    post_.push_back(nominal_of(x_post));
  else
    post_.back() = nominal_of(x_post);
  open_ = false;
  P_post_ = x_post.P;
  have_post_ = true;
}

void RtsSmoother::predicted(const ErrorCov& Phi, const InsState& x_pred) {
  if (!have_post_ || open_) throw std::logic_error("rts smoother: predicted() without a posterior before it");
  // C = P_post Phi' P_pred^-1, i.e. C' = P_pred^-1 (Phi P_post) (both covariances symmetric).
  const Eigen::LLT<ErrorCov> llt(x_pred.P);
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("rts smoother: predicted covariance not positive definite");
  const ErrorCov PhiP = Phi * P_post_;
  gain_.push_back(llt.solve(PhiP).transpose());
  pred_.push_back(nominal_of(x_pred));
  open_ = true;
}

std::vector<NominalState> RtsSmoother::smooth(const InsState& x_last) const {
  std::vector<NominalState> post = post_;
  if (open_)
    post.push_back(nominal_of(x_last));
  else if (!post.empty())
    post.back() = nominal_of(x_last);
  const std::size_t n = post.size();
  std::vector<NominalState> out(n);
  if (n == 0) return out;
  out[n - 1] = post[n - 1];
  ErrorVector e = ErrorVector::Zero();  // smoothed error of node k + 1, relative to its posterior
  for (std::size_t k = n - 1; k-- > 0;) {
    const ErrorVector d = state_difference(pred_[k], post[k + 1]);
    e = gain_[k] * (e + d);
    out[k] = add_error(post[k], e);
  }
  return out;
}

}  // namespace memsnav::nav::ins
