#include "memsnav/io/channels.hpp"

#include <algorithm>

#include "memsnav/core/error.hpp"

namespace memsnav::io {

void ChannelColumns::clear() {
  t_ns.clear();
  for (auto& v : values) v.clear();
  saturated.clear();
  line.clear();
  gap_before.clear();
}

namespace {

std::vector<SelectedChannel> select(const Source& src, const ChannelSelection& sel) {
  const Layout& lay = src.layout();
  std::vector<std::size_t> idx;
  if (sel.channels.empty()) {
    for (std::size_t i = 0; i < lay.size(); ++i) idx.push_back(i);
  } else {
    for (const auto& name : sel.channels) {
      const auto i = lay.find(name);
      if (!i) {
        std::string list;
        for (const auto& c : lay.channels) list += (list.empty() ? "" : ", ") + c.name;
        throw InputError(src.position().file, 0, name, "no such channel (channels: " + list + ")");
      }
      idx.push_back(*i);
    }
  }
  std::vector<SelectedChannel> out;
  for (std::size_t i : idx) {
    const ChannelInfo& c = lay.channels[i];
    SelectedChannel s;
    s.name = c.name;
    s.index = i;
    s.file_unit = c.unit;
    s.unit = c.unit;
    s.quantity = channel_quantity(c.name, c.unit);
    const UnitInfo ui = unit_info(c.unit);
    s.needs_calibration = c.unit == Unit::counts || c.unit == Unit::V || c.unit == Unit::mV;
    if (sel.values == ChannelSelection::Values::si && ui.physical) {
      s.converted = true;
      s.unit = ui.si_unit;
    }
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace

ChannelStream::ChannelStream(const std::string& spec, const ChannelSelection& selection, const SourceOptions& options)
    : ChannelStream(open_source(spec, options), selection) {}

ChannelStream::ChannelStream(std::unique_ptr<Source> source, const ChannelSelection& selection)
    : source_(std::move(source)) {
  if (!source_) throw std::invalid_argument("ChannelStream: no source");
  channels_ = select(*source_, selection);
  for (const auto& c : channels_) {
    const UnitInfo ui = unit_info(c.file_unit);
    factor_.push_back(c.converted ? ui.si_factor : 1.0);
    offset_.push_back(c.converted ? ui.si_offset : 0.0);
  }
}

ChannelStream::~ChannelStream() = default;

bool ChannelStream::fetch() {
  if (ended_) return false;
  if (!source_->next(frame_)) {
    ended_ = true;
    return false;
  }
  line_ = source_->position_line();
  return true;
}

void ChannelStream::append(ChannelColumns& out) const {
  out.t_ns.push_back(frame_.t_ns);
  std::uint32_t sat = 0;
  for (std::size_t c = 0; c < channels_.size(); ++c) {
    const std::size_t i = channels_[c].index;
    out.values[c].push_back(factor_[c] * frame_.value[i] + offset_[c]);
    if (frame_.is_saturated(i)) sat |= 1U << c;
  }
  out.saturated.push_back(sat);
  out.line.push_back(line_);
}

void ChannelStream::mark_gaps(ChannelColumns& out, std::size_t from) {
  const TimeAxisCheck* axis = source_->time_axis();
  if (!axis) return;
  const std::uint64_t first = delivered_ - (out.rows() - from);  // sample index of row `from`
  const auto& gaps = axis->gaps();
  while (next_gap_ < gaps.size() && gaps[next_gap_].index < first) ++next_gap_;
  while (next_gap_ < gaps.size() && gaps[next_gap_].index < delivered_) {
    out.gap_before.push_back(from + static_cast<std::size_t>(gaps[next_gap_].index - first));
    ++next_gap_;
  }
}

bool ChannelStream::next_block(ChannelColumns& out, std::size_t max_rows) {
  out.values.resize(channels_.size());
  out.clear();
  if (max_rows == 0) max_rows = 1;
  const TimeAxisCheck* axis = source_->time_axis();
  // Hold rows back until the gap threshold is fixed, so that gap_before is complete for them.
  if (axis && !axis->settled() && !ended_) {
    held_.values.resize(channels_.size());
    while (!axis->settled() && fetch()) append(held_);
  }
  if (held_pos_ < held_.rows()) {
    const std::size_t n = std::min(max_rows, held_.rows() - held_pos_);
    if (held_pos_ == 0 && n == held_.rows()) {
      std::swap(out, held_);  // the whole probe in one block: no copy
      held_pos_ = held_.rows();
    } else {
      const auto b = static_cast<std::ptrdiff_t>(held_pos_), e = static_cast<std::ptrdiff_t>(held_pos_ + n);
      out.t_ns.assign(held_.t_ns.begin() + b, held_.t_ns.begin() + e);
      for (std::size_t c = 0; c < channels_.size(); ++c)
        out.values[c].assign(held_.values[c].begin() + b, held_.values[c].begin() + e);
      out.saturated.assign(held_.saturated.begin() + b, held_.saturated.begin() + e);
      out.line.assign(held_.line.begin() + b, held_.line.begin() + e);
      held_pos_ += n;
    }
    if (held_pos_ >= held_.rows()) {
      held_ = ChannelColumns{};
      held_pos_ = 0;
    }
    delivered_ += n;
  }
  while (out.rows() < max_rows && fetch()) {
    append(out);
    ++delivered_;
  }
  mark_gaps(out, 0);
  return out.rows() > 0;
}

ChannelData read_channels(const std::string& spec, const ChannelSelection& selection, const SourceOptions& options) {
  ChannelStream s(spec, selection, options);
  ChannelData d;
  d.channels = s.channels();
  ChannelColumns block;
  d.data.values.resize(d.channels.size());
  while (s.next_block(block)) {
    const std::size_t base = d.data.rows();
    d.data.t_ns.insert(d.data.t_ns.end(), block.t_ns.begin(), block.t_ns.end());
    for (std::size_t c = 0; c < d.channels.size(); ++c)
      d.data.values[c].insert(d.data.values[c].end(), block.values[c].begin(), block.values[c].end());
    d.data.saturated.insert(d.data.saturated.end(), block.saturated.begin(), block.saturated.end());
    d.data.line.insert(d.data.line.end(), block.line.begin(), block.line.end());
    for (std::size_t g : block.gap_before) d.data.gap_before.push_back(base + g);
  }
  const Source& src = s.source();
  d.file = src.position().file;
  d.info = src.info();
  d.stats = src.stats();
  if (const TimeAxisCheck* axis = src.time_axis()) {
    d.gaps = axis->gaps();
    d.median_dt_ns = axis->median_dt_ns();
    d.bursty_time = axis->bursty();
  }
  if (d.data.rows() == 0) throw InputError(d.file, 0, "", "no samples");
  return d;
}

}  // namespace memsnav::io
