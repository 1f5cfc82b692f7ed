// Why this file is long: the two-position formula, the tumble-from-recordings pipeline (one function
// per step) and the tumble simulator share one spelling of poses (parse_pose, pose_label, "+x".."0").
#include "memsnav/calib/tumble.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <sstream>

#include "memsnav/core/error.hpp"

namespace memsnav::calib {

TumbleAxis tumble_axis(double vp, double vm, double v0, const std::string& source) {
  if (!std::isfinite(vp) || !std::isfinite(vm))
    throw InputError(source, 0, "", "tumble readings must be finite numbers");
  if (vp == vm)
    throw InputError(source, 0, "", "+1 g and -1 g readings are equal: the axis was not turned over (or is dead)");
  TumbleAxis a;
  a.scale_per_g = 0.5 * (vp - vm);
  a.bias = 0.5 * (vp + vm);
  a.zero_g_mismatch = std::isfinite(v0) ? v0 - a.bias : std::numeric_limits<double>::quiet_NaN();
  return a;
}

std::vector<TumbleAxis> tumble_axes(const std::vector<double>& vp, const std::vector<double>& vm,
                                    const std::string& source) {
  if (vp.size() != vm.size() || vp.empty() || vp.size() > 3)
    throw InputError(source, 0, "", "need 1-3 axes with one +1 g and one -1 g reading each");
  std::vector<TumbleAxis> out;
  for (std::size_t i = 0; i < vp.size(); ++i) out.push_back(tumble_axis(vp[i], vm[i], std::nan(""), source));
  return out;
}

SixPositionResult six_position_fit(const std::vector<Eigen::Vector3d>& v, const std::vector<Eigen::Vector3d>& f,
                                   const std::string& source) {
  const std::size_t n = v.size();
  if (f.size() != n) throw InputError(source, 0, "", "readings and applied-g orientations differ in count");
  if (n < 4)
    throw InputError(source, 0, "", "six-position fit needs at least 4 positions (6 recommended: each axis up and "
                                    "down), got " + std::to_string(n));
  // Unknowns per output axis j: row M_j (3) and b_j; design A = [f^T 1].
  Eigen::MatrixXd A(static_cast<Eigen::Index>(n), 4);
  Eigen::MatrixXd Y(static_cast<Eigen::Index>(n), 3);
  for (std::size_t i = 0; i < n; ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    A.row(r) << f[i].transpose(), 1.0;
    Y.row(r) = v[i].transpose();
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& s = svd.singularValues();
  SixPositionResult res;
  res.condition_number = s(3) > 0.0 ? s(0) / s(3) : std::numeric_limits<double>::infinity();
  if (!(s(3) > 1e-9 * s(0)))
    throw InputError(source, 0, "", "the applied-g orientations do not span 3-D plus offset (each axis must be seen "
                                    "both up and down, e.g. +x,-x,+y,-y,+z,-z): bias and scale are not separable");
  const Eigen::MatrixXd X = svd.solve(Y);  // 4 x 3
  res.M = X.topRows(3).transpose();
  res.bias = X.row(3).transpose();
  res.scale_per_g = res.M.diagonal();
  res.cross_axis = res.M;
  for (int j = 0; j < 3; ++j) res.cross_axis.row(j) /= res.M(j, j);
  res.cross_axis -= Eigen::Matrix3d::Identity();
  double ss = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    res.residual.push_back(v[i] - (res.M * f[i] + res.bias));
    ss += res.residual.back().squaredNorm();
  }
  res.rms_residual = std::sqrt(ss / static_cast<double>(3 * n));
  return res;
}

// ------------------------------------------------------------------------------------ from recordings

void interval_stats(const std::vector<Eigen::Vector3d>& v, const SampleInterval& iv, std::size_t batches,
                    Eigen::Vector3d& mean, Eigen::Vector3d& stdev, Eigen::Vector3d& sem) {
  const std::size_t n = iv.size();
  mean = interval_mean(v, iv);
  stdev.setZero();
  sem.setZero();
  if (n < 2) return;
  for (std::size_t i = iv.begin; i < iv.end; ++i) stdev += (v[i] - mean).cwiseAbs2();
  stdev = (stdev / static_cast<double>(n - 1)).cwiseSqrt();
  if (batches >= 2 && n >= 2 * batches) {
    // Batch means: the spread of the means of `batches` consecutive blocks; correlated samples (RC
    // filter, slow drift) make s/sqrt(n) too optimistic, block means see the correlation.
    const std::size_t len = n / batches;
    std::vector<Eigen::Vector3d> bm;
    for (std::size_t b = 0; b < batches; ++b)
      bm.push_back(interval_mean(v, {iv.begin + b * len, iv.begin + (b + 1) * len}));
    Eigen::Vector3d m = Eigen::Vector3d::Zero(), s2 = Eigen::Vector3d::Zero();
    for (const auto& x : bm) m += x;
    m /= static_cast<double>(batches);
    for (const auto& x : bm) s2 += (x - m).cwiseAbs2();
    sem = (s2 / static_cast<double>(batches - 1) / static_cast<double>(batches)).cwiseSqrt();
  } else {
    sem = stdev / std::sqrt(static_cast<double>(n));
  }
}

namespace {

const char* kAxisName[3] = {"x", "y", "z"};

std::string pose_label(int axis, double sign) { return std::string(sign > 0 ? "+" : "-") + kAxisName[axis]; }

// Axis index and sign of "+x" ... "-z"; axis -1 for "0".
bool parse_pose(const std::string& p, int& axis, int& sign) {
  if (p == "0") {
    axis = -1;
    sign = 0;
    return true;
  }
  if (p.size() != 2 || (p[0] != '+' && p[0] != '-') || p[1] < 'x' || p[1] > 'z') return false;
  axis = p[1] - 'x';
  sign = p[0] == '+' ? 1 : -1;
  return true;
}

std::string fmt_s(double v) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(1);
  os << v;
  return os.str();
}

std::string where(const TumbleInterval& iv) {
  return iv.source + " " + fmt_s(iv.t_begin_s) + "-" + fmt_s(iv.t_end_s) + " s";
}

TumbleInterval combine(const std::vector<TumbleInterval>& all, const std::vector<std::size_t>& idx) {
  TumbleInterval c = all[idx.front()];
  if (idx.size() == 1) {
    c.merged = idx;
    return c;
  }
  double N = 0.0;
  Eigen::Vector3d m = Eigen::Vector3d::Zero(), e2 = Eigen::Vector3d::Zero(), ss = Eigen::Vector3d::Zero();
  for (std::size_t i : idx) {
    const double n = static_cast<double>(all[i].samples);
    N += n;
    m += n * all[i].mean;
    e2 += (n * all[i].sem).cwiseAbs2();
  }
  m /= N;
  for (std::size_t i : idx) {
    const double n = static_cast<double>(all[i].samples);
    ss += (n - 1.0) * all[i].stdev.cwiseAbs2() + n * (all[i].mean - m).cwiseAbs2();
  }
  c.mean = m;
  c.sem = e2.cwiseSqrt() / N;
  c.stdev = (ss / std::max(N - 1.0, 1.0)).cwiseSqrt();
  c.samples = static_cast<std::size_t>(N);
  c.merged = idx;
  std::string src;
  for (std::size_t i : idx)
    if (src.find(all[i].source) == std::string::npos) src += (src.empty() ? "" : " + ") + all[i].source;
  c.source = src;
  c.t_begin_s = all[idx.front()].t_begin_s;
  c.t_end_s = all[idx.back()].t_end_s;
  return c;
}

// Static intervals of every recording with their statistics, appended to R.intervals. Returns, per
// interval, the index of its recording when that recording's pose was named, else -1.
std::vector<int> collect_intervals(const std::vector<TumbleRecording>& recs, const TumbleOptions& opt, TumbleResult& R) {
  const auto na = static_cast<Eigen::Index>(opt.axes);
  std::vector<int> named_rec;  // per interval: index of its recording when the pose was named, else -1
  for (std::size_t r = 0; r < recs.size(); ++r) {
    const TumbleRecording& rec = recs[r];
    if (!rec.pose.empty()) {
      int ax = 0, sg = 0;
      if (!parse_pose(rec.pose, ax, sg) || ax >= opt.axes || (ax < 0 && opt.axes == 3))
        throw InputError(rec.name, 0, "pose",
                         "pose '" + rec.pose + "' is not one of " +
                             std::string(opt.axes == 1 ? "+x -x 0" : opt.axes == 2 ? "+x -x +y -y 0" : "+x -x +y -y +z -z") +
                             " for a " + std::to_string(opt.axes) + "-axis unit");
    }
    std::vector<Eigen::Vector3d> acc = rec.acc;
    for (auto& a : acc) {
      if (!a.head(na).allFinite()) throw InputError(rec.name, 0, "", "non-finite accelerometer reading");
      for (Eigen::Index k = na; k < 3; ++k) a(k) = 0.0;
    }
    StaticDetectOptions d = opt.detect;
    d.source_name = rec.name;
    const StaticDetection det = detect_static_intervals(rec.t_s, acc, d);
    if (det.intervals.empty() && rec.pose.empty() && recs.size() > 1) {
      // One of several recordings searched for poses: say so and go on (a missing pose is caught below).
      R.notes.push_back(rec.name + ": no static interval of at least " + fmt_s(d.min_duration_s) + " s (not used)");
      continue;
    }
    if (det.intervals.empty())
      throw InputError(rec.name, 0, "",
                       "no static interval of at least " + fmt_s(d.min_duration_s) +
                           " s found (threshold " + std::to_string(d.threshold_multiplier) +
                           " x the quiet level): hold each pose still longer, or raise --threshold-multiplier");
    for (const auto& iv : det.intervals) {
      TumbleInterval ti;
      ti.source = rec.name;
      ti.samples_range = iv;
      ti.t_begin_s = rec.t_s[iv.begin];
      ti.t_end_s = rec.t_s[iv.end - 1];
      ti.samples = iv.size();
      interval_stats(acc, iv, opt.batches, ti.mean, ti.stdev, ti.sem);
      ti.pose = rec.pose;
      R.intervals.push_back(ti);
      named_rec.push_back(rec.pose.empty() ? -1 : static_cast<int>(r));
    }
  }
  return named_rec;
}

// The classification frame (R.centre, R.one_g per axis): the median of the interval means (most tumble
// poses read ~0 g on a given axis) and the largest deviation from it as 1 g, or the user's priors.
void classification_frame(const TumbleOptions& opt, const std::string& src0, TumbleResult& R) {
  const auto na = static_cast<Eigen::Index>(opt.axes);
  if (R.intervals.empty()) throw InputError(src0, 0, "", "no static interval found in any recording");
  if (R.intervals.size() == 1 && !(opt.nominal_bias && opt.nominal_scale_per_g))
    throw InputError(src0, 0, "", "only one static interval found (" + where(R.intervals.front()) +
                                      "): a tumble needs every measured axis at +1 g and at -1 g");
  for (Eigen::Index k = 0; k < na; ++k) {
    std::vector<double> m;
    for (const auto& iv : R.intervals) m.push_back(iv.mean(k));
    std::sort(m.begin(), m.end());
    const double med = m.size() % 2 ? m[m.size() / 2] : 0.5 * (m[m.size() / 2 - 1] + m[m.size() / 2]);
    R.centre(k) = opt.nominal_bias ? (*opt.nominal_bias)(k) : med;
    double mx = 0.0;
    for (double v : m) mx = std::max(mx, std::abs(v - R.centre(k)));
    R.one_g(k) = opt.nominal_scale_per_g ? std::abs((*opt.nominal_scale_per_g)(k)) : mx;
    if (!(R.one_g(k) > 0.0))
      throw InputError(src0, 0, "", std::string("axis ") + kAxisName[k] +
                                        " reads the same in every static interval: it was never turned to +-1 g "
                                        "(or give --nominal-scale-per-g)");
  }
}

// Detected pose of every interval ("+x" ... "-z", "0", "tilted"); a named pose that disagrees is noted.
void classify_intervals(const TumbleOptions& opt, TumbleResult& R) {
  const auto na = static_cast<Eigen::Index>(opt.axes);
  const double c_tilt = std::cos(opt.max_tilt_deg * std::numbers::pi / 180.0);
  const double s_tilt = std::sin(opt.max_tilt_deg * std::numbers::pi / 180.0);
  for (auto& iv : R.intervals) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    for (Eigen::Index k = 0; k < na; ++k) d(k) = (iv.mean(k) - R.centre(k)) / R.one_g(k);
    Eigen::Index kmax = 0;
    d.head(na).cwiseAbs().maxCoeff(&kmax);
    iv.dominant_fraction = std::abs(d(kmax));
    iv.alignment = opt.axes == 3 ? iv.dominant_fraction / std::max(d.norm(), 1e-300)
                                 : 1.0 - std::abs(iv.dominant_fraction - 1.0);
    const bool on_axis = opt.axes == 3 ? iv.alignment >= c_tilt && d.norm() > 0.5 && d.norm() < 1.5
                                       : iv.dominant_fraction >= c_tilt && iv.dominant_fraction < 1.5;
    if (on_axis)
      iv.detected_pose = pose_label(static_cast<int>(kmax), d(kmax));
    else if (opt.axes < 3 && iv.dominant_fraction <= s_tilt)
      iv.detected_pose = "0";
    else
      iv.detected_pose = "tilted";
    if (iv.pose.empty()) {
      iv.pose = iv.detected_pose;
    } else if (iv.pose != iv.detected_pose) {
      R.notes.push_back(where(iv) + ": named pose " + iv.pose + " but the readings look like " + iv.detected_pose +
                        " (dominant-axis fraction " + std::to_string(iv.dominant_fraction) + ")");
    }
  }
}

// The poses a unit of opt.axes axes needs, in report order ("0" last and optional).
std::vector<std::string> pose_order(int axes) {
  std::vector<std::string> order;
  for (int k = 0; k < axes; ++k) {
    order.push_back(pose_label(k, 1.0));
    order.push_back(pose_label(k, -1.0));
  }
  if (axes < 3) order.push_back("0");
  return order;
}

using PoseUnits = std::map<std::string, std::vector<std::vector<std::size_t>>>;  // pose -> units -> interval idx

// Intervals of a file whose pose was named are one unit (merged); every other interval is a unit of its
// own; tilted intervals are left out.
PoseUnits group_units(const TumbleResult& R, const std::vector<int>& named_rec) {
  PoseUnits units;
  std::map<std::pair<std::string, int>, std::size_t> named_unit;
  for (std::size_t i = 0; i < R.intervals.size(); ++i) {
    const std::string& p = R.intervals[i].pose;
    if (p == "tilted") continue;
    auto& u = units[p];
    if (named_rec[i] >= 0) {
      const auto key = std::make_pair(p, named_rec[i]);
      const auto it = named_unit.find(key);
      if (it != named_unit.end()) {
        u[it->second].push_back(i);
        continue;
      }
      named_unit[key] = u.size();
    }
    u.push_back({i});
  }
  return units;
}

// Every static interval with its pose, for error messages.
std::string found_list(const TumbleResult& R) {
  std::string s;
  for (const auto& iv : R.intervals) {
    s += "\n  " + where(iv) + ": " + iv.pose;
    if (iv.pose == "tilted")
      s += " (dominant axis carries " + std::to_string(iv.dominant_fraction) + " of 1 g)";
    else if (iv.pose != iv.detected_pose)
      s += " (named; the readings look like " + iv.detected_pose + ")";
  }
  return s;

}

// Missing poses and (with the error policy) duplicated ones are reported together; with opt.partial a
// missing pose leaves its axis undetermined instead.
void check_coverage(const std::vector<std::string>& order, const PoseUnits& units, const TumbleOptions& opt,
                    const std::string& src0, TumbleResult& R) {
  std::vector<std::string> missing;
  for (const auto& p : order) {
    if (p == "0") continue;  // optional
    if (!units.count(p)) missing.push_back(p);
  }
  // Duplicates (policy error) and missing poses are reported together: a repeated pose often explains
  // a missing one (a file named with the wrong pose, a pose skipped in a continuous recording).
  std::string dup_msg;
  if (opt.duplicates == TumbleOptions::Duplicates::error)
    for (const auto& p : order) {
      // A 0 g pose repeats by nature (1-/2-axis: gravity along any unmeasured direction): merged.
      if (p == "0" || !units.count(p) || units.at(p).size() < 2) continue;
      dup_msg += "\ntumble pose " + p + " found " + std::to_string(units.at(p).size()) + " times:";
      for (const auto& idx : units.at(p)) dup_msg += "\n  " + where(combine(R.intervals, idx));
    }
  if (!dup_msg.empty())
    dup_msg += "\n(use --duplicates merge, longest or aligned to accept, or cut the recording; a repeated pose often "
               "means another one was skipped)";
  if (!missing.empty() && opt.partial && dup_msg.empty()) {
    for (const auto& p : missing) R.undetermined.push_back(std::string(1, p[1]) + ": pose " + p + " missing");
    bool any = false;
    for (int k = 0; k < opt.axes; ++k)
      any = any || (units.count(pose_label(k, 1.0)) && units.count(pose_label(k, -1.0)));
    if (!any)
      throw InputError(src0, 0, "", "no axis has both its +1 g and -1 g pose; static intervals found:" + found_list(R));
  } else if (!missing.empty() || !dup_msg.empty()) {
    std::string m;
    for (const auto& p : missing) m += (m.empty() ? "" : ", ") + p;
    std::string msg;
    if (!missing.empty())
      msg = "tumble pose(s) " + m + " missing (" + std::to_string(opt.axes) +
            "-axis unit needs each measured axis at +1 g and -1 g)";
    if (!dup_msg.empty()) msg += (msg.empty() ? dup_msg.substr(1) : dup_msg);
    throw InputError(src0, 0, "", msg + "\nstatic intervals found:" + found_list(R));
  }
}

// One interval per pose (R.poses), duplicates resolved by opt.duplicates; used intervals are marked.
void choose_poses(const std::vector<std::string>& order, const PoseUnits& units, const TumbleOptions& opt,
                  TumbleResult& R) {
  for (const auto& p : order) {
    if (!units.count(p)) continue;
    const auto& u = units.at(p);
    std::vector<TumbleInterval> cand;
    for (const auto& idx : u) cand.push_back(combine(R.intervals, idx));
    std::size_t pick = 0;
    if (u.size() > 1) {
      const bool merge = opt.duplicates == TumbleOptions::Duplicates::merge ||
                         (p == "0" && opt.duplicates == TumbleOptions::Duplicates::error);
      if (merge) {
        std::vector<std::size_t> all;
        for (const auto& idx : u) all.insert(all.end(), idx.begin(), idx.end());
        cand = {combine(R.intervals, all)};
      } else if (opt.duplicates == TumbleOptions::Duplicates::longest) {
        for (std::size_t c = 1; c < cand.size(); ++c)
          if (cand[c].samples > cand[pick].samples) pick = c;
      } else {
        for (std::size_t c = 1; c < cand.size(); ++c)
          if (cand[c].alignment > cand[pick].alignment) pick = c;
      }
    }
    TumbleInterval chosen = cand[pick];
    chosen.pose = p;
    chosen.used = true;
    for (std::size_t i : chosen.merged) R.intervals[i].used = true;
    R.poses.push_back(chosen);
  }
}

const TumbleInterval* pose_of(const TumbleResult& R, const std::string& p) {
  for (const auto& q : R.poses)
    if (q.pose == p) return &q;
  return nullptr;
}

// The per-axis two-position formula (R.axis); an axis without both poses is NaN (partial).
void fit_axes(const TumbleOptions& opt, TumbleResult& R) {
  const TumbleInterval* zero = pose_of(R, "0");
  for (int k = 0; k < opt.axes; ++k) {
    const TumbleInterval* pp = pose_of(R, pose_label(k, 1.0));
    const TumbleInterval* pm = pose_of(R, pose_label(k, -1.0));
    if (!pp || !pm) {  // partial: not determined
      TumbleAxis a;
      a.scale_per_g = a.bias = a.zero_g_mismatch = std::numeric_limits<double>::quiet_NaN();
      R.axis.push_back(a);
      continue;
    }
    TumbleAxis a = tumble_axis(pp->mean(k), pm->mean(k), zero ? zero->mean(k) : std::nan(""), where(*pp));
    a.scale_se = 0.5 * std::hypot(pp->sem(k), pm->sem(k));
    a.bias_se = a.scale_se;
    if (zero) a.zero_g_mismatch_se = std::hypot(zero->sem(k), a.bias_se);
    R.axis.push_back(a);
  }
}

// 3-axis units: scale and bias corrected for the tilt of each pose (R.axis_tilt_corrected).
void tilt_correct(TumbleResult& R) {
  // Tilt correction: v+ = b + S c+, v- = b - S c-, c = on-axis share of 1 g from the other two axes.
  std::vector<TumbleAxis> ax = R.axis;
  const TumbleInterval* P[3][2];
  for (int k = 0; k < 3; ++k) {
    P[k][0] = pose_of(R, pose_label(k, 1.0));
    P[k][1] = pose_of(R, pose_label(k, -1.0));
  }
  int it = 0;
  for (; it < 100; ++it) {
    double change = 0.0;
    std::vector<TumbleAxis> nx = ax;
    for (int k = 0; k < 3; ++k) {
      double c[2];
      for (int s2 = 0; s2 < 2; ++s2) {
        double off = 0.0;
        for (int jx = 0; jx < 3; ++jx)
          if (jx != k) {
            const double f = (P[k][s2]->mean(jx) - ax[static_cast<std::size_t>(jx)].bias) / ax[static_cast<std::size_t>(jx)].scale_per_g;
            off += f * f;
          }
        c[s2] = std::sqrt(std::max(0.0, 1.0 - off));
      }
      if (!(c[0] + c[1] > 0.5))
        throw InputError(where(*P[k][0]), 0, "", "tilt correction failed: poses of axis " + std::string(kAxisName[k]) +
                                                     " are too far off the axis");
      const double vp = P[k][0]->mean(k), vm = P[k][1]->mean(k);
      auto& a = nx[static_cast<std::size_t>(k)];
      a.scale_per_g = (vp - vm) / (c[0] + c[1]);
      a.bias = (vp * c[1] + vm * c[0]) / (c[0] + c[1]);
      const double se = std::hypot(P[k][0]->sem(k), P[k][1]->sem(k)) / (c[0] + c[1]);
      a.scale_se = se;
      a.bias_se = se;
      change = std::max(change, std::abs(a.scale_per_g - ax[static_cast<std::size_t>(k)].scale_per_g) /
                                    std::abs(a.scale_per_g));
    }
    ax = nx;
    if (change < 1e-13) break;
  }
  R.axis_tilt_corrected = ax;
  R.tilt_iterations = it + 1;
}

// |a| and tilt of every chosen pose under the fitted axes (R.checks).
void pose_checks(const TumbleOptions& opt, TumbleResult& R) {
  const auto na = static_cast<Eigen::Index>(opt.axes);
  for (const auto& q : R.poses) {
    TumblePoseCheck c;
    c.pose = q.pose;
    Eigen::Vector3d a = Eigen::Vector3d::Zero();
    for (Eigen::Index k = 0; k < na; ++k) {
      const auto& ax = R.axis[static_cast<std::size_t>(k)];
      a(k) = (q.mean(k) - ax.bias) / ax.scale_per_g;
    }
    c.norm_g = a.allFinite() ? a.norm() : std::numeric_limits<double>::quiet_NaN();
    int pa = 0, ps = 0;
    parse_pose(q.pose, pa, ps);
    if (pa >= 0)
      c.tilt_deg = std::acos(std::clamp(std::abs(a(pa)) / std::max(c.norm_g, 1e-300), 0.0, 1.0)) * 180.0 / std::numbers::pi;
    else
      c.tilt_deg = std::asin(std::min(1.0, c.norm_g)) * 180.0 / std::numbers::pi;
    if (!R.axis_tilt_corrected.empty()) {
      Eigen::Vector3d b;
      for (Eigen::Index k = 0; k < 3; ++k) {
        const auto& ax = R.axis_tilt_corrected[static_cast<std::size_t>(k)];
        b(k) = (q.mean(k) - ax.bias) / ax.scale_per_g;
      }
      c.norm_g_tilt_corrected = b.norm();
    }
    R.checks.push_back(c);
  }
}

// 3-axis units: the unused intervals as an independent check, and the six-position cross-axis fit.
void unused_check_and_six_position(const std::string& src0, TumbleResult& R) {
  auto norm_with = [](const std::vector<TumbleAxis>& ax, const Eigen::Vector3d& m) {
    Eigen::Vector3d a;
    for (Eigen::Index k = 0; k < 3; ++k) {
      const auto& x = ax[static_cast<std::size_t>(k)];
      a(k) = (m(k) - x.bias) / x.scale_per_g;
    }
    return a.norm();
  };
  double s1 = 0.0, s2 = 0.0, m1 = 0.0, m2 = 0.0;
  std::size_t nu = 0;
  for (const auto& iv : R.intervals) {
    if (iv.used) continue;
    const double e1 = norm_with(R.axis, iv.mean) - 1.0, e2 = norm_with(R.axis_tilt_corrected, iv.mean) - 1.0;
    s1 += e1 * e1;
    s2 += e2 * e2;
    m1 = std::max(m1, std::abs(e1));
    m2 = std::max(m2, std::abs(e2));
    ++nu;
  }
  if (nu > 0) {
    R.unused_check.intervals = nu;
    R.unused_check.rms_g = std::sqrt(s1 / static_cast<double>(nu));
    R.unused_check.max_g = m1;
    R.unused_check.rms_g_tilt_corrected = std::sqrt(s2 / static_cast<double>(nu));
    R.unused_check.max_g_tilt_corrected = m2;
  }
  std::vector<Eigen::Vector3d> v, f;
  for (const auto& q : R.poses) {
    int pa = 0, ps = 0;
    parse_pose(q.pose, pa, ps);
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e(pa) = ps;
    v.push_back(q.mean);
    f.push_back(e);
  }
  R.six = six_position_fit(v, f, src0);
}

}  // namespace

TumbleResult tumble_from_recordings(const std::vector<TumbleRecording>& recs, const TumbleOptions& opt) {
  const std::string src0 = recs.empty() ? std::string("<tumble>") : recs.front().name;
  if (opt.axes < 1 || opt.axes > 3) throw InputError(src0, 0, "axes", "a tumble needs 1, 2 or 3 measured axes");
  if (recs.empty()) throw InputError(src0, 0, "", "no tumble recordings given");
  TumbleResult R;
  R.axes = opt.axes;
  const std::vector<int> named_rec = collect_intervals(recs, opt, R);
  classification_frame(opt, src0, R);
  classify_intervals(opt, R);
  const std::vector<std::string> order = pose_order(opt.axes);
  const PoseUnits units = group_units(R, named_rec);
  check_coverage(order, units, opt, src0, R);
  choose_poses(order, units, opt, R);
  fit_axes(opt, R);
  const bool complete = R.undetermined.empty();
  if (opt.axes == 3 && complete) tilt_correct(R);
  pose_checks(opt, R);
  if (opt.axes == 3 && complete) unused_check_and_six_position(src0, R);
  return R;
}

// ------------------------------------------------------------------------------------------ simulator

TumbleSim simulate_tumble(const TumbleSimSpec& sp) {
  if (sp.axes < 1 || sp.axes > 3 || sp.sequence.empty() || !(sp.rate_hz > 0.0))
    throw InputError("<simulate_tumble>", 0, "", "need 1-3 axes, a non-empty pose sequence and a positive rate");
  std::mt19937_64 eng(sp.seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  std::vector<Eigen::Vector3d> dir;
  for (const auto& p : sp.sequence) {
    int ax = 0, sg = 0;
    if (!parse_pose(p, ax, sg)) throw InputError("<simulate_tumble>", 0, "sequence", "bad pose '" + p + "'");
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    if (ax < 0)
      e(2) = 1.0;
    else
      e(ax) = sg;
    if (sp.pose_tilt_deg > 0.0) {
      const Eigen::Vector3d w(nd(eng), nd(eng), nd(eng));
      const Eigen::Vector3d t = w - w.dot(e) * e;  // random tilt direction, perpendicular to e
      const double ang = sp.pose_tilt_deg * std::numbers::pi / 180.0;
      if (t.norm() > 0) e = std::cos(ang) * e + std::sin(ang) * t.normalized();
    }
    dir.push_back(e);
  }
  auto slerp = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s) -> Eigen::Vector3d {
    const double c = std::clamp(a.dot(b), -1.0, 1.0);
    const double om = std::acos(c);
    if (om < 1e-9) return a;
    return (std::sin((1.0 - s) * om) * a + std::sin(s * om) * b) / std::sin(om);
  };
  TumbleSim out;
  const double dt = 1.0 / sp.rate_hz;
  double t = 0.0;
  auto emit = [&](const Eigen::Vector3d& f) {
    Eigen::Vector3d v = sp.M * f + sp.bias;
    for (int k = 0; k < 3; ++k) v(k) = k < sp.axes ? v(k) + sp.noise * nd(eng) : 0.0;
    out.t_s.push_back(t);
    out.v.push_back(v);
    t += dt;
  };
  for (std::size_t p = 0; p < dir.size(); ++p) {
    const double hold = p == 0 ? sp.init_s + sp.pose_s : sp.pose_s;
    out.pose_begin_s.push_back(t);
    for (double h = 0.0; h < hold; h += dt) emit(dir[p]);
    out.pose_end_s.push_back(t - dt);
    if (p + 1 == dir.size()) break;
    // Hand-held move: smooth rotation of the gravity direction (via a perpendicular axis when the next
    // pose is opposite) plus handling shake that vanishes at both ends.
    const Eigen::Vector3d a = dir[p], b = dir[p + 1];
    Eigen::Vector3d mid = a + b;
    if (mid.norm() < 1e-6) {
      Eigen::Vector3d q = std::abs(a(0)) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
      mid = q - q.dot(a) * a;
    }
    mid.normalize();
    for (double h = 0.0; h < sp.move_s; h += dt) {
      const double tau = h / sp.move_s;
      const double s = 0.5 * (1.0 - std::cos(std::numbers::pi * tau));
      const Eigen::Vector3d g = s < 0.5 ? slerp(a, mid, 2.0 * s) : slerp(mid, b, 2.0 * s - 1.0);
      const double env = std::sin(std::numbers::pi * tau);
      emit(g + sp.shake_g * env * Eigen::Vector3d(nd(eng), nd(eng), nd(eng)));
    }
  }
  return out;
}

}  // namespace memsnav::calib
