#pragma once
// Reading chosen channels of any source (open_source spec) in the file's unit or in SI, whole
// (read_channels) or in blocks for files too big for memory (ChannelStream: constant memory).
// SI conversion uses the unit table (unit_info) for physical units only; counts, V and mV need the
// sensor profile and calibration (the SI IMU-sample stage) and are returned as they are, marked.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "memsnav/core/sample.hpp"
#include "memsnav/core/source.hpp"
#include "memsnav/core/time_axis.hpp"
#include "memsnav/io/sources.hpp"

namespace memsnav::io {

/// Which channels, in which unit.
struct ChannelSelection {
  /// Channel names as in the source's layout; empty = every channel. Unknown names are an
  /// InputError naming the file and listing the channels.
  std::vector<std::string> channels;
  /// file_unit: values as recorded. si: physical units converted (g -> m/s^2, dps -> rad/s, degC -> K,
  /// uT -> T, ...); counts/V/mV/unitless left as recorded (SelectedChannel::needs_calibration).
  enum class Values { file_unit, si } values = Values::file_unit;
};

/// One selected channel.
struct SelectedChannel {
  std::string name;          ///< as in the layout
  std::size_t index = 0;     ///< index in the source's layout (bit of Frame::saturated)
  Unit file_unit = Unit::unitless;  ///< unit in the file
  Unit unit = Unit::unitless;       ///< unit of the values delivered (SI unit when converted)
  Quantity quantity = Quantity::unknown;  ///< channel_quantity(name, file_unit)
  bool converted = false;          ///< values were converted to SI
  bool needs_calibration = false;  ///< counts/V/mV: a profile and calibration are needed for SI
};

/// Rows of the selected channels, column-wise.
struct ChannelColumns {
  std::vector<std::int64_t> t_ns;                ///< sample times, ns (strictly increasing)
  std::vector<std::vector<double>> values;       ///< values[c][row] for selected channel c
  std::vector<std::uint32_t> saturated;          ///< per row: bit c = selected channel c clipped
  std::vector<std::size_t> line;                 ///< per row: 1-based source line (0 if none)
  std::vector<std::size_t> gap_before;           ///< rows (indices into this block) preceded by a time gap
  std::size_t rows() const { return t_ns.size(); }
  void clear();
};

/// A whole recording's selected channels.
struct ChannelData {
  std::string file;                       ///< SourcePosition::file of the source
  RecordingInfo info;
  std::vector<SelectedChannel> channels;
  ChannelColumns data;
  std::vector<TimeGap> gaps;              ///< time gaps (policy is the caller's)
  std::int64_t median_dt_ns = 0;          ///< median sample interval, ns (0 if unknown)
  bool bursty_time = false;               ///< timestamps come in bursts (TimeAxisCheck::bursty)
  SourceStats stats;
};

/// Read the selected channels of `spec` into memory. InputError for bad input, for fewer than 1 row
/// ("no samples") and for unknown channel names.
ChannelData read_channels(const std::string& spec, const ChannelSelection& selection,
                          const SourceOptions& options = {});

/// Streaming form: a source plus the selected channels, delivered in blocks. Rows are held back until
/// the source's time axis has fixed its gap threshold (at most TimeAxisOptions::probe rows), so that
/// gap_before is complete in every block.
class ChannelStream {
 public:
  ChannelStream(const std::string& spec, const ChannelSelection& selection, const SourceOptions& options = {});
  /// Wrap an open source.
  ChannelStream(std::unique_ptr<Source> source, const ChannelSelection& selection);
  ~ChannelStream();
  ChannelStream(const ChannelStream&) = delete;
  ChannelStream& operator=(const ChannelStream&) = delete;

  const std::vector<SelectedChannel>& channels() const { return channels_; }
  Source& source() { return *source_; }
  const Source& source() const { return *source_; }
  /// Replace `out` by the next up to max_rows rows; false (and out empty) at end of data.
  bool next_block(ChannelColumns& out, std::size_t max_rows = 65536);
  /// Rows delivered so far.
  std::uint64_t rows() const { return delivered_; }

 private:
  bool fetch();
  void append(ChannelColumns& out) const;  // frame_ as one row, without gap marking
  void mark_gaps(ChannelColumns& out, std::size_t from);  // gap_before for rows [from, out.rows())
  std::unique_ptr<Source> source_;
  std::vector<SelectedChannel> channels_;
  std::vector<double> factor_, offset_;
  Frame frame_;
  std::size_t line_ = 0;
  ChannelColumns held_;    // rows read before the gap threshold was fixed (column form: compact)
  std::size_t held_pos_ = 0;
  std::size_t next_gap_ = 0;
  std::uint64_t delivered_ = 0;
  bool ended_ = false;
};

}  // namespace memsnav::io
