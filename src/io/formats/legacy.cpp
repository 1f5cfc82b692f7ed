#include "memsnav/io/formats/legacy.hpp"

#include <cmath>
#include <stdexcept>
#include <system_error>

#include "memsnav/core/error.hpp"

namespace memsnav::io {

namespace {
const std::filesystem::path& check_dir(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw InputError(dir.string(), 0, "", "not a folder (a legacy recording is a folder with timing.txt, "
                                          "accelx.txt, accely.txt, gyro.txt)");
  return dir;
}
}  // namespace

LegacyFolderSource::LegacyFolderSource(const std::filesystem::path& dir, int adc_bits)
    : reader_(check_dir(dir), adc_bits),
      timing_file_((dir / legacy_files::kTiming).string()) {
  layout_ = legacy_layout();
  info_.device = "replay:legacy:" + dir.string();
  info_.file = dir.string();
  info_.time_source = "timing.txt";
  info_.extra.emplace_back("adc_bits", std::to_string(adc_bits));
  const auto cal = dir / legacy_files::kCal;
  std::error_code ec;
  if (std::filesystem::exists(cal, ec)) {
    try {
      cal_ = read_cal_file(cal);
    } catch (const InputError&) {
      cal_.reset();  // reference only: the run measures its own bias
    }
  }
}

bool LegacyFolderSource::next(Frame& out) {
  LegacySample s;
  if (!reader_.next(s)) return false;
  out = Frame{};
  out.t_ns = s.t_ns;
  const std::int64_t c[3] = {s.acc_x_counts, s.acc_y_counts, s.gyro_counts};
  for (std::size_t i = 0; i < 3; ++i) out.value[i] = static_cast<double>(c[i]);
  out.saturated = s.saturated;
  stamp(out);
  return true;
}

SourcePosition LegacyFolderSource::position() const { return SourcePosition{timing_file_, reader_.samples()}; }

// ---------------------------------------------------------------------------------------------------

LegacyFolderSink::LegacyFolderSink(const std::filesystem::path& dir, int adc_bits) : dir_(dir), bits_(adc_bits) {}

LegacyFolderSink::~LegacyFolderSink() = default;  // the writer removes uncommitted temporaries

void LegacyFolderSink::open(const Layout& layout, const RecordingInfo& /*info*/) {
  if (w_) throw std::logic_error("LegacyFolderSink: open twice");
  const auto need = [&](const char* name) {
    const auto i = layout.find(name);
    if (!i) throw std::invalid_argument(std::string("LegacyFolderSink: a legacy folder needs channel ") + name);
    if (layout.channels[*i].unit != Unit::counts)
      throw std::invalid_argument(std::string("LegacyFolderSink: channel ") + name + " must be counts");
    return *i;
  };
  ix_ = need("acc_x_counts");
  iy_ = need("acc_y_counts");
  ig_ = need("gyro_z_counts");
  w_ = std::make_unique<LegacyFolderWriter>(dir_, bits_);
}

void LegacyFolderSink::write(const Frame& f) {
  if (!w_) throw std::logic_error("LegacyFolderSink: write before open");
  const auto count = [&](std::size_t i) {
    const double v = f.value[i];
    if (!(v >= -9.2e18 && v <= 9.2e18) || v != std::floor(v))
      throw std::invalid_argument("LegacyFolderSink: value " + std::to_string(v) + " is not a count");
    return static_cast<std::int64_t>(v);
  };
  w_->push(f.t_ns, count(ix_), count(iy_), count(ig_));
}

void LegacyFolderSink::close() {
  if (!w_) throw std::logic_error("LegacyFolderSink: close before open");
  w_->close();
}

void LegacyFolderSink::abort() { w_.reset(); }

std::size_t LegacyFolderSink::frames() const { return w_ ? w_->samples() : 0; }

LegacyFolderWriter& LegacyFolderSink::writer() {
  if (!w_) throw std::logic_error("LegacyFolderSink: writer before open");
  return *w_;
}

}  // namespace memsnav::io
