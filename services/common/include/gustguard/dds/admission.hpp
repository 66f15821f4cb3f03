#pragma once
// The checks a received control sample passes before it may act, in this order, each rejection
// counted and logged under the reader's topic (Rejections, health.rejected): its writer
// (docs/architecture.md, "Authority": the gate's roles with a run key, first come without), its
// contents (check() against the run's envelope), then its tick or seq (scheme::TickGate).
#include <string>

#include "gustguard/dds/node.hpp"
#include "gustguard/dds/validation.hpp"

namespace gustguard::dds {

// The writer and the contents of `m`, taken by `reader` from `from`.
template <class Msg, class R>
bool admit(Rejections& rej, const R& reader, scheme::WriterGate& writers, const WriterId& from,
           const Msg& m, const Envelope& envelope) {
  if (!admitted(writers, reader, from)) {
    std::string who;
    for (const std::string& r : writers.roles()) who += (who.empty() ? "" : " or ") + r;
    rej.accept(reader.topic_name(), m.hdr().seq(),
               "from a writer that is not this run's " + (who.empty() ? "writer" : who));
    return false;
  }
  return rej.accept(reader.topic_name(), m.hdr().seq(), check(m, envelope));
}

// Tick (or seq) `t` of a sample of `topic` against `ticks`, the receiver being at `now` (-1: it
// has no tick of its own); `unit` names t in the log ("tick", "seq").
bool admit_tick(Rejections& rej, const std::string& topic, long long seq, scheme::TickGate& ticks,
                long t, long now, const char* unit = "tick");

// A state sample: its writer and contents (admit), then its seq, monotone per writer (`seqs`).
template <class Msg, class R>
bool admit_state(Rejections& rej, const R& reader, scheme::WriterGate& writers,
                 const WriterId& from, const Msg& m, const Envelope& envelope,
                 scheme::TickGate& seqs) {
  return admit(rej, reader, writers, from, m, envelope) &&
         admit_tick(rej, reader.topic_name(), m.hdr().seq(), seqs, m.hdr().seq(), -1, "seq");
}

}  // namespace gustguard::dds
