// The resend planner of `memsnav serve` (serve_resend.hpp, docs/telemetry.md "Resend").
#include "serve_resend.hpp"

#include <algorithm>
#include <cstdint>
#include <iterator>
#include <limits>

namespace memsnav::app::detail {

namespace tel = io::telemetry;

void SeqSet::insert(SeqRange r) {
  if (r.from == 0 || r.from > r.to) return;
  // Merge with every run that overlaps or touches [from, to].
  auto it = runs_.upper_bound(r.from);
  if (it != runs_.begin()) {
    auto prev = std::prev(it);
    if (prev->second + 1 >= r.from) {
      if (prev->second >= r.to) return;  // already inside
      r.from = prev->first;
      it = prev;
    }
  }
  while (it != runs_.end() && it->first <= r.to + 1) {
    r.to = std::max(r.to, it->second);
    it = runs_.erase(it);
  }
  runs_.emplace(r.from, r.to);
}

bool SeqSet::contains(std::uint64_t seq) const {
  auto it = runs_.upper_bound(seq);
  if (it == runs_.begin()) return false;
  return std::prev(it)->second >= seq;
}

std::vector<SeqRange> SeqSet::missing_in(SeqRange r) const {
  std::vector<SeqRange> out;
  std::uint64_t next = r.from;
  auto it = runs_.upper_bound(r.from);
  if (it != runs_.begin()) --it;
  for (; it != runs_.end() && it->first <= r.to && next <= r.to; ++it) {
    if (it->second < next) continue;
    if (it->first > next) out.push_back({next, it->first - 1});
    next = it->second + 1;
  }
  if (next <= r.to) out.push_back({next, r.to});
  return out;
}

std::uint64_t SeqSet::holes(std::uint64_t top, const SeqSet& other, std::size_t max_ranges, std::uint64_t max_seqs,
                            std::vector<SeqRange>& first) const {
  first.clear();
  std::uint64_t count = 0, listed = 0, next = 1;  // next: the lowest seq not yet covered
  auto a = runs_.begin();
  auto b = other.runs_.begin();
  const auto note = [&](std::uint64_t from, std::uint64_t to) {
    count += to - from + 1;
    if (first.size() < max_ranges && listed < max_seqs) {
      const std::uint64_t n = std::min(to - from + 1, max_seqs - listed);
      first.push_back({from, from + n - 1});
      listed += n;
    }
  };
  while (next <= top) {
    // The covering run (of either set) that starts lowest.
    const bool use_a = a != runs_.end() && (b == other.runs_.end() || a->first <= b->first);
    if (!use_a && b == other.runs_.end()) break;
    const auto run = use_a ? *a : *b;
    if (use_a) ++a;
    else ++b;
    if (run.second < next) continue;
    if (run.first > next) note(next, std::min(run.first - 1, top));
    next = std::max(next, run.second + 1);
  }
  if (next <= top) note(next, top);
  return count;
}

void ResendPlanner::seed(const std::string& unit, const std::vector<SeqRange>& stored,
                         const std::vector<SeqRange>& given_up) {
  Unit& u = units_[unit];
  for (const auto& r : stored) u.have.insert(r);
  for (const auto& r : given_up) {
    u.given_up.insert(r);
    u.given_up_seqs += r.size();
  }
}

void ResendPlanner::stored(const std::string& unit, std::uint64_t seq) { units_[unit].have.insert(seq); }

void ResendPlanner::status(const std::string& unit, bool online, std::optional<std::uint64_t> last_seq) {
  Unit& u = units_[unit];
  u.online = online;
  if (last_seq) u.announced = std::max(u.announced, *last_seq);
  if (online) u.attempts = 0;  // a unit back online is asked afresh
}

std::vector<SeqRange> ResendPlanner::gone(const std::string& unit, const std::vector<SeqRange>& ranges) {
  Unit& u = units_[unit];
  std::vector<SeqRange> out;
  for (const auto& r : ranges) {
    for (const auto& m : u.have.missing_in(r)) {
      for (const auto& n : u.given_up.missing_in(m)) {
        out.push_back(n);
        u.given_up_seqs += n.size();
      }
    }
  }
  for (const auto& r : out) u.given_up.insert(r);
  return out;
}

std::vector<ResendPlanner::Request> ResendPlanner::due(std::int64_t now_ns, std::vector<Request>& given_up) {
  std::vector<Request> out;
  for (auto& [name, u] : units_) {
    const std::uint64_t top = std::max(u.have.max(), u.announced);
    std::vector<SeqRange> ask;
    u.missing = u.have.holes(top, u.given_up, tel::kMaxResendRanges, tel::kMaxResendSeqs, ask);
    u.first.assign(ask.begin(), ask.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(ask.size(), 16)));
    if (u.missing == 0) {
      u.holes_since.reset();
      u.attempts = 0;
      continue;
    }
    if (!u.holes_since) u.holes_since = now_ns;
    if (!u.online || now_ns - *u.holes_since < policy_.grace_ns) continue;
    if (u.last_request && now_ns - *u.last_request < policy_.retry_ns) continue;
    if (u.attempts > 0 && u.missing < u.missing_at_request) u.attempts = 0;  // the last request helped
    if (u.attempts >= policy_.max_attempts) {
      // Whole holes, not the capped request: a bogus tail (a seq far beyond the unit's real counter)
      // is given up at once instead of 5000 seqs per round.
      Request g{name, {}};
      (void)u.have.holes(top, u.given_up, tel::kMaxResendRanges, std::numeric_limits<std::uint64_t>::max(), ask);
      for (const auto& r : ask) {
        u.given_up.insert(r);
        u.given_up_seqs += r.size();
        g.ranges.push_back(r);
      }
      given_up.push_back(std::move(g));
      u.attempts = 0;
      u.missing = u.have.holes(top, u.given_up, tel::kMaxResendRanges, tel::kMaxResendSeqs, ask);
      u.first.assign(ask.begin(), ask.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(ask.size(), 16)));
      continue;
    }
    out.push_back({name, ask});
    u.last_request = now_ns;
    ++u.attempts;
    u.missing_at_request = u.missing;
    ++u.requests;
    ++requests_;
  }
  return out;
}

std::map<std::string, ResendPlanner::View> ResendPlanner::view() const {
  std::map<std::string, View> out;
  for (const auto& [name, u] : units_) out[name] = View{u.missing, u.first, u.requests, u.given_up_seqs};
  return out;
}

}  // namespace memsnav::app::detail
