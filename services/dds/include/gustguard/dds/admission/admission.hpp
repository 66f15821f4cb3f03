#pragma once
// The checks a received control sample passes before it may act, in this order, each rejection
// counted and logged under the reader's topic (Rejections, health.rejected): its writer
// (docs/architecture.md, "Authority": the gate's roles with a run key, first come without), its
// contents (check() against the run's envelope), then its tick or seq (scheme::TickGate).
#include <chrono>
#include <cstdint>
#include <string>
#include <utility>

#include "gustguard/dds/admission/validation.hpp"
#include "gustguard/dds/participant/participant.hpp"
#include "gustguard/scheme/sample_gate.hpp"

namespace gustguard::dds {

// Command authority (scheme::WriterGate): may the sample `reader` took from `from` act? Asks the
// reader for its matched writers only when `from` holds no place.
// With a run key, only writers whose participant proved one of the gate's roles.
template <class R>
bool admitted(scheme::WriterGate& gate, const R& reader, const WriterId& from) {
  const double now_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  const Participant& p = reader.participant();
  if (p.keyed()) {
    if (gate.admits_proven(from, now_s, [&](const WriterId& w) { return p.proven_role(w); }))
      return true;
    // Proven foreign (Participant::is_foreign): the logger counts its samples without storing them.
    p.mark_foreign_if_unproven(from);
    return false;
  }
  return gate.admits(from, now_s, [&] { return reader.matched_writers(); });
}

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

// The take-and-admit loop of a service's input, in one place: takes every sample `reader` has
// into `m` (its receipt time [ns] into *rx, if given) and calls on_admitted(m) for each that
// passes the checks above, in their order, each rejection counted in `rej`:
//   take_admitted         its writer and contents (admit);
//   take_admitted_ticks   then its tick against `ticks`, the receiver being at `now` (admit_tick);
//   take_admitted_states  then its seq against `seqs`, monotone per writer (admit_state).
// A service whose tick check depends on the sample (indi's plans: per source) or comes after
// other work (the bound monitor: after the end-of-run flag) calls admit_tick from on_admitted.
template <class Msg, class R, class Admits, class OnAdmitted>
void take_each(R& reader, Msg& m, std::uint64_t* rx, Admits&& admits, OnAdmitted&& on_admitted) {
  WriterId from{};
  while (reader.take(m, rx, &from)) {
    if (admits(from)) on_admitted(static_cast<const Msg&>(m));
  }
}

template <class Msg, class R, class OnAdmitted>
void take_admitted(Rejections& rej, R& reader, scheme::WriterGate& writers,
                   const Envelope& envelope, Msg& m, OnAdmitted&& on_admitted,
                   std::uint64_t* rx = nullptr) {
  take_each(
      reader, m, rx,
      [&](const WriterId& from) { return admit(rej, reader, writers, from, m, envelope); },
      std::forward<OnAdmitted>(on_admitted));
}

template <class Msg, class R, class OnAdmitted>
void take_admitted_ticks(Rejections& rej, R& reader, scheme::WriterGate& writers,
                         const Envelope& envelope, scheme::TickGate& ticks, long now, Msg& m,
                         OnAdmitted&& on_admitted, std::uint64_t* rx = nullptr) {
  take_each(
      reader, m, rx,
      [&](const WriterId& from) {
        return admit(rej, reader, writers, from, m, envelope) &&
               admit_tick(rej, reader.topic_name(), m.hdr().seq(), ticks, m.hdr().tick(), now);
      },
      std::forward<OnAdmitted>(on_admitted));
}

template <class Msg, class R, class OnAdmitted>
void take_admitted_states(Rejections& rej, R& reader, scheme::WriterGate& writers,
                          const Envelope& envelope, scheme::TickGate& seqs, Msg& m,
                          OnAdmitted&& on_admitted, std::uint64_t* rx = nullptr) {
  take_each(
      reader, m, rx,
      [&](const WriterId& from) {
        return admit_state(rej, reader, writers, from, m, envelope, seqs);
      },
      std::forward<OnAdmitted>(on_admitted));
}

}  // namespace gustguard::dds
