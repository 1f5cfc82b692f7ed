// Exact in-memory Allan-family deviations (NIST SP 1065, section 5) and tau lists.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "memsnav/allan/allan.hpp"

namespace memsnav::allan {

std::optional<Kind> parse_kind(std::string_view name) {
  if (name == "adev") return Kind::adev;
  if (name == "oadev") return Kind::oadev;
  if (name == "mdev") return Kind::mdev;
  if (name == "hdev") return Kind::hdev;
  if (name == "ohdev") return Kind::ohdev;
  if (name == "tdev") return Kind::tdev;
  return std::nullopt;
}

std::string_view kind_name(Kind k) {
  switch (k) {
    case Kind::adev: return "adev";
    case Kind::oadev: return "oadev";
    case Kind::mdev: return "mdev";
    case Kind::hdev: return "hdev";
    case Kind::ohdev: return "ohdev";
    case Kind::tdev: return "tdev";
  }
  return "?";
}

int kind_diff_order(Kind k) { return (k == Kind::hdev || k == Kind::ohdev) ? 3 : 2; }
bool kind_overlapping(Kind k) { return !(k == Kind::adev || k == Kind::hdev); }
bool kind_modified(Kind k) { return k == Kind::mdev || k == Kind::tdev; }

std::size_t n_terms(Kind k, std::size_t n, std::size_t m) {
  if (m == 0 || n < 2) return 0;
  const auto sub = [](std::size_t a, std::size_t b) { return a > b ? a - b : std::size_t{0}; };
  switch (k) {
    case Kind::adev: return sub((n - 1) / m, 1);
    case Kind::hdev: return sub((n - 1) / m, 2);
    case Kind::oadev: return sub(n, 2 * m);
    case Kind::ohdev: return sub(n, 3 * m);
    case Kind::mdev:
    case Kind::tdev: return n + 1 > 3 * m ? n + 1 - 3 * m : 0;
  }
  return 0;
}

std::size_t min_phase_points(Kind k, std::size_t m) {
  const std::size_t d = static_cast<std::size_t>(kind_diff_order(k));
  return d * m + 1;
}

// Octave list stops where Stable32 stops (m <= (N-1)/4 for the Allan kinds, /5 ... for Hadamard would
// be stricter; we keep every m with at least one term, capped at (N-1)/4 so that the last point still
// averages a few terms - the reference tables end there too).
static std::size_t max_factor(Kind k, std::size_t n) {
  if (n < 2) return 0;
  std::size_t cap = (n - 1) / 4;
  while (cap > 0 && n_terms(k, n, cap) == 0) --cap;
  return cap;
}

std::vector<std::size_t> octave_factors(Kind k, std::size_t n) {
  std::vector<std::size_t> f;
  const std::size_t top = max_factor(k, n);
  for (std::size_t m = 1; m <= top; m *= 2) f.push_back(m);
  return f;
}

std::vector<std::size_t> decade_factors(Kind k, std::size_t n, int per_decade) {
  if (per_decade < 1) throw std::invalid_argument("per_decade must be >= 1");
  std::vector<std::size_t> f;
  const std::size_t top = max_factor(k, n);
  for (int j = 0;; ++j) {
    const double v = std::round(std::pow(10.0, static_cast<double>(j) / per_decade));
    const auto m = static_cast<std::size_t>(v);
    if (m > top) break;
    if (f.empty() || f.back() != m) f.push_back(m);
  }
  return f;
}

std::vector<std::size_t> all_factors(Kind k, std::size_t n) {
  std::vector<std::size_t> f;
  const std::size_t top = max_factor(k, n);
  f.reserve(top);
  for (std::size_t m = 1; m <= top; ++m) f.push_back(m);
  return f;
}

std::vector<double> rate_to_phase(std::span<const double> rate, double tau0_s, double y_ref) {
  std::vector<double> x;
  x.reserve(rate.size() + 1);
  x.push_back(0.0);
  double acc = 0.0;
  for (const double y : rate) {
    acc += (y - y_ref) * tau0_s;
    x.push_back(acc);
  }
  return x;
}

std::optional<double> deviation_phase(std::span<const double> x, double tau0_s, Kind k, std::size_t m) {
  if (!(tau0_s > 0.0)) throw std::invalid_argument("tau0_s must be > 0");
  const std::size_t n = x.size();
  const std::size_t terms = n_terms(k, n, m);
  if (terms == 0) return std::nullopt;
  const double md = static_cast<double>(m);
  const double tau = md * tau0_s;
  double sum = 0.0;
  switch (k) {
    case Kind::adev:
      for (std::size_t t = 0; t < terms; ++t) {
        const std::size_t i = t * m;
        const double d = x[i + 2 * m] - 2.0 * x[i + m] + x[i];
        sum += d * d;
      }
      return std::sqrt(sum / (2.0 * static_cast<double>(terms) * tau * tau));
    case Kind::oadev:
      for (std::size_t i = 0; i < terms; ++i) {
        const double d = x[i + 2 * m] - 2.0 * x[i + m] + x[i];
        sum += d * d;
      }
      return std::sqrt(sum / (2.0 * static_cast<double>(terms) * tau * tau));
    case Kind::hdev:
    case Kind::ohdev: {
      const std::size_t step = k == Kind::hdev ? m : 1;
      for (std::size_t t = 0; t < terms; ++t) {
        const std::size_t i = t * step;
        const double d = x[i + 3 * m] - 3.0 * x[i + 2 * m] + 3.0 * x[i + m] - x[i];
        sum += d * d;
      }
      return std::sqrt(sum / (6.0 * static_cast<double>(terms) * tau * tau));
    }
    case Kind::mdev:
    case Kind::tdev: {
      // inner_j = sum_{i=j}^{j+m-1} d_i, d_i = x_{i+2m} - 2 x_{i+m} + x_i; updated by one term in, one out.
      const auto d = [&](std::size_t i) { return x[i + 2 * m] - 2.0 * x[i + m] + x[i]; };
      double inner = 0.0;
      for (std::size_t i = 0; i < m; ++i) inner += d(i);
      for (std::size_t j = 0; j < terms; ++j) {
        if (j > 0) inner += d(j + m - 1) - d(j - 1);
        sum += inner * inner;
      }
      const double mvar = sum / (2.0 * md * md * static_cast<double>(terms) * tau * tau);
      if (k == Kind::mdev) return std::sqrt(mvar);
      return tau * std::sqrt(mvar / 3.0);
    }
  }
  return std::nullopt;
}

}  // namespace memsnav::allan

