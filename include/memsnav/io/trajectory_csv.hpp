#pragma once
// A navigator's track as CSV: header "t_s,x_m,y_m,z_m,yaw_deg", one row per sample, navigation frame
// (docs/conventions.md: x initial forward, y initial right, z down; yaw clockwise positive), origin at
// the start. Numbers in shortest round-trip form; written under a temporary name and renamed on close().
#include <cstdint>
#include <filesystem>
#include <memory>

#include "memsnav/nav/navigator.hpp"

namespace memsnav::io {

class TrajectoryCsvWriter {
 public:
  explicit TrajectoryCsvWriter(const std::filesystem::path& path);
  ~TrajectoryCsvWriter();
  TrajectoryCsvWriter(const TrajectoryCsvWriter&) = delete;
  TrajectoryCsvWriter& operator=(const TrajectoryCsvWriter&) = delete;

  /// One row: time (ns, written as s), position p_nb_n (m), heading (deg).
  void push(std::int64_t t_ns, const Eigen::Vector3d& p_nb_n, double yaw_deg);
  /// Rename into place. Without close() the temporary is removed.
  void close();
  std::size_t rows() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace memsnav::io
