#include "memsnav/io/trajectory_csv.hpp"

#include <string>

#include "memsnav/io/atomic_file.hpp"
#include "memsnav/io/legacy_folder.hpp"

namespace memsnav::io {

struct TrajectoryCsvWriter::Impl {
  explicit Impl(const std::filesystem::path& p) : file(p) {}
  AtomicFile file;
  std::string line;
  std::size_t rows = 0;
};

TrajectoryCsvWriter::TrajectoryCsvWriter(const std::filesystem::path& path) : impl_(std::make_unique<Impl>(path)) {
  impl_->file.stream() << "t_s,x_m,y_m,z_m,yaw_deg\n";
}

TrajectoryCsvWriter::~TrajectoryCsvWriter() = default;

void TrajectoryCsvWriter::push(std::int64_t t_ns, const Eigen::Vector3d& p, double yaw_deg) {
  char buf[40];
  std::string& l = impl_->line;
  l.assign(buf, format_seconds(t_ns, buf));
  for (const double v : {p.x(), p.y(), p.z(), yaw_deg}) {
    l += ',';
    l.append(buf, format_double(v, buf));
  }
  l += '\n';
  impl_->file.stream() << l;
  ++impl_->rows;
}

void TrajectoryCsvWriter::close() { impl_->file.commit(); }

std::size_t TrajectoryCsvWriter::rows() const { return impl_->rows; }

}  // namespace memsnav::io
