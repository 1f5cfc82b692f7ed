#pragma once
// Resend requests of `memsnav serve` (docs/telemetry.md, "Resend"). A broker that dies hard loses the
// messages it had acknowledged to a unit but not yet delivered; the unit, having its PUBACKs, never
// sends them again by itself. The planner keeps, per unit, the seqs the store holds (runs of
// consecutive seqs), the highest seq the unit announced (status "last_seq") and the seqs given up; the
// holes are the seqs up to the highest known that are neither stored nor given up. A hole older than
// the grace time is asked for (rate-limited per unit, retried) until it is filled, the unit says it is
// gone, or it stays unanswered for max_attempts requests. Pure bookkeeping on a steady clock passed in
// (ServeRequest::steady_clock_ns); the ingest loop (serve.cpp) publishes the requests and records the
// given-up gaps in the store.
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "memsnav/io/telemetry.hpp"

namespace memsnav::app::detail {

using SeqRange = io::telemetry::SeqRange;

/// A set of seqs held as disjoint, non-adjacent runs.
class SeqSet {
 public:
  void insert(std::uint64_t seq) { insert(SeqRange{seq, seq}); }
  void insert(SeqRange r);
  bool contains(std::uint64_t seq) const;
  std::uint64_t max() const { return runs_.empty() ? 0 : runs_.rbegin()->second; }
  std::size_t runs() const { return runs_.size(); }
  /// The seqs of r that are not in the set, ascending.
  std::vector<SeqRange> missing_in(SeqRange r) const;
  /// Seqs in [1, top] in neither this set nor `other`: their count, and the first ranges of them, at
  /// most max_ranges ranges and max_seqs seqs (the last range cut to fit).
  std::uint64_t holes(std::uint64_t top, const SeqSet& other, std::size_t max_ranges, std::uint64_t max_seqs,
                      std::vector<SeqRange>& first) const;

 private:
  std::map<std::uint64_t, std::uint64_t> runs_;  // from -> to
};

struct ResendPolicy {
  std::int64_t grace_ns = 1'000'000'000;  ///< a hole is asked for once it is this old (a reconnecting
                                          ///< unit's own backfill usually fills it sooner), ns
  std::int64_t retry_ns = 2'000'000'000;  ///< least time between two requests to one unit, ns
  int max_attempts = 10;                  ///< requests without progress, while the unit is online, before
                                          ///< its holes are given up as "no_answer"
};

class ResendPlanner {
 public:
  explicit ResendPlanner(ResendPolicy policy = {}) : policy_(policy) {}

  /// A unit known from the store at start: its stored runs and the gaps given up earlier.
  void seed(const std::string& unit, const std::vector<SeqRange>& stored, const std::vector<SeqRange>& given_up);
  /// A state or event of the unit arrived (stored now or before).
  void stored(const std::string& unit, std::uint64_t seq);
  /// A status message: online or not, and the highest seq the unit had produced (when it said).
  void status(const std::string& unit, bool online, std::optional<std::uint64_t> last_seq);
  /// The unit's "gone" answer. Returns the parts newly given up (neither stored nor given up before).
  std::vector<SeqRange> gone(const std::string& unit, const std::vector<SeqRange>& ranges);

  struct Request {
    std::string unit;
    std::vector<SeqRange> ranges;  ///< at most kMaxResendRanges ranges, kMaxResendSeqs seqs
  };
  /// Requests due at now_ns (steady clock, ns). Holes given up for want of an answer are appended to
  /// given_up (unit, ranges) and not asked for again.
  std::vector<Request> due(std::int64_t now_ns, std::vector<Request>& given_up);

  /// What the API shows per unit.
  struct View {
    std::uint64_t missing = 0;        ///< seqs in holes now (being asked for, or waiting for the unit)
    std::vector<SeqRange> first;      ///< the first holes (at most 16)
    std::uint64_t requests = 0;       ///< resend requests sent to the unit
    std::uint64_t given_up = 0;       ///< seqs given up (gone or no answer)
  };
  std::map<std::string, View> view() const;
  /// Resend requests sent, over all units.
  std::uint64_t requests() const { return requests_; }

 private:
  struct Unit {
    SeqSet have, given_up;
    std::uint64_t announced = 0;
    bool online = true;
    std::optional<std::int64_t> holes_since, last_request;
    int attempts = 0;
    std::uint64_t missing = 0, missing_at_request = 0, requests = 0, given_up_seqs = 0;
    std::vector<SeqRange> first;
  };
  ResendPolicy policy_;
  std::map<std::string, Unit> units_;
  std::uint64_t requests_ = 0;
};

}  // namespace memsnav::app::detail
