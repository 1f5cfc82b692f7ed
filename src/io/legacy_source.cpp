#include "memsnav/io/legacy_source.hpp"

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
    : reader_(check_dir(dir), adc_bits), max_count_((std::int64_t{1} << adc_bits) - 1) {
  layout_.channels = {{"acc_x_counts", Unit::counts}, {"acc_y_counts", Unit::counts}, {"gyro_z_counts", Unit::counts}};
  info_.device = "replay:legacy:" + dir.string();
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
  for (std::size_t i = 0; i < 3; ++i) {
    out.value[i] = static_cast<double>(c[i]);
    if (c[i] == 0 || c[i] == max_count_) out.saturated |= 1U << i;
  }
  return true;
}

}  // namespace memsnav::io
