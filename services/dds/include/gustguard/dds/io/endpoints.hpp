#pragma once
// A participant's typed writers and readers: QoS from named XML profiles, the offered and
// requested deadlines from the scenario (deadline.hpp), the matched writers a reader has seen, and
// Reader::on_data, which runs a handler inline on Fast DDS's receive thread (architecture.md,
// "Inline handlers").

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "gustguard/dds/io/deadline.hpp"
#include "gustguard/dds/participant/participant.hpp"
#include "gustguard/dds/participant/sample_filter.hpp"

namespace gustguard::dds {

template <class Msg, class PubSub>
class Writer {
 public:
  // `deadline`: the offered deadline, counted by write() (deadline.hpp).
  Writer(Participant& p, const std::string& topic_name, const std::string& profile,
         Deadline deadline = {})
      : topic_name_(topic_name), deadline_(deadline.period_s) {
    fdds::DataWriterQos q = p.writer_qos(profile);
    if (deadline.declare && deadline.period_s > 0.0)
      q.deadline().period = to_duration(deadline.period_s);
    fdds::Topic* t = p.topic(topic_name, fdds::TypeSupport(new GuardedType<PubSub, Msg>()));
    writer_ = p.publisher()->create_datawriter(t, q);
    if (writer_ == nullptr) throw std::runtime_error("cannot create writer on " + topic_name);
  }
  // Drops what is still unacknowledged before the participant deletes the writer: at the end of
  // a run everything is acknowledged already (the services wait for it); after a stop, Fast DDS
  // 2.9 released a large unacknowledged history one sample at a time while its heartbeat event
  // built GAPs for the holes this left, each under the writer's lock, and a stopped lockstep
  // plant hung in its participant's deletion for more than 30 s (gdb: RTPSWriter::deinit against
  // StatefulWriter::add_gaps_for_holes_in_history_).
  ~Writer() {
    size_t removed = 0;
    if (writer_ != nullptr) writer_->clear_history(&removed);
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  Writer(Writer&&) = delete;
  const std::string& topic_name() const { return topic_name_; }
  // Writes msg; false (logged by the caller) if Fast DDS refused it. `source_ns` [ns], when not
  // 0: the sample's DDS source timestamp instead of the time of writing (in indi's commands:
  // when indi took the plan they use, for the worker's clock-offset exchange).
  bool write(Msg& msg, std::uint64_t source_ns = 0) {
    const bool ok =
        source_ns == 0
            ? writer_->write(&msg)
            : writer_->write_w_timestamp(
                  &msg, fdds::HANDLE_NIL,
                  eprosima::fastrtps::Time_t(static_cast<int32_t>(source_ns / 1000000000ull),
                                             static_cast<uint32_t>(source_ns % 1000000000ull))) ==
                  eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
    if (ok) {
      ++written_;
      if (deadline_.enabled()) deadline_.sample(wall_ns());
    }
    return ok;
  }
  int matched() const {
    fdds::PublicationMatchedStatus s;
    writer_->get_publication_matched_status(s);
    return s.current_count;
  }
  // Until every matched reader acknowledged every sample (reliable), at most `timeout`.
  bool wait_acked(std::chrono::milliseconds timeout) {
    const Duration d(static_cast<int32_t>(timeout.count() / 1000),
                     static_cast<uint32_t>((timeout.count() % 1000) * 1000000));
    return writer_->wait_for_acknowledgments(d) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }
  // Offered-deadline misses so far: periods between writes, and since the last one.
  std::uint64_t deadline_misses() const { return deadline_.misses(wall_ns()); }
  // The run is over: the silence after the last sample is not a miss of the run.
  void end_deadline_count() { deadline_.end(wall_ns()); }
  std::uint64_t written() const { return written_; }
  fdds::DataWriter* get() const { return writer_; }

 private:
  std::string topic_name_;
  fdds::DataWriter* writer_ = nullptr;
  std::uint64_t written_ = 0;
  DeadlineMonitor deadline_;
};

template <class Msg, class PubSub>
class Reader {
 public:
  // every_nth > 1: only samples with seq % every_nth == 0 (and the end-of-run marker) reach this
  // reader, filtered on the writer's side (sample_filter.hpp); for Header-first types.
  // `deadline`: the requested deadline, counted by take() from each sample's reception time
  // (deadline.hpp).
  Reader(Participant& p, const std::string& topic_name, const std::string& profile,
         Deadline deadline = {}, long every_nth = 1)
      : participant_(&p), topic_name_(topic_name), deadline_(deadline.period_s) {
    fdds::DataReaderQos q = p.reader_qos(profile);
    // Every payload, whatever its length, must reach the guard to be counted (guarded_type.hpp):
    // Fast DDS 2.9.1's reader history refuses a payload longer than the type, uncounted, under
    // both preallocated policies (an XML profile's default is PREALLOCATED; with_realloc too,
    // measured), and takes it under a dynamic one. Reusable: payloads are allocated while the
    // history fills, then reused.
    q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
    if (deadline.declare && deadline.period_s > 0.0)
      q.deadline().period = to_duration(deadline.period_s);
    fdds::Topic* t = p.topic(topic_name, fdds::TypeSupport(new GuardedType<PubSub, Msg>()));
    decode_ = p.decode_counter(t);
    fdds::TopicDescription* d = t;
    if (every_nth > 1) d = every_nth_topic(p.get(), t, every_nth);
    // The listener from the start, so that no match is missed; data only once on_data() asks.
    handler_ = participant_->make_handler();
    reader_ =
        p.subscriber()->create_datareader(d, q, handler_, fdds::StatusMask::subscription_matched());
    if (reader_ == nullptr) throw std::runtime_error("cannot create reader on " + topic_name);
    // Data only: Fast DDS's own deadline status is not used (deadline.hpp), so it never wakes
    // the waitset.
    reader_->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
  }
  ~Reader() { stop_handler(); }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;
  const std::string& topic_name() const { return topic_name_; }
  fdds::Condition& condition() { return reader_->get_statuscondition(); }
  // Runs `f` on Fast DDS's receive thread whenever data arrives, instead of waking a waitset (do
  // not attach condition() then). `f` drains the reader with take() and must never wait. Set it
  // before the service reports ready: a sample already queued wakes nobody until the next one.
  // Fast DDS holds the reader's lock while `f` runs, so a lock `f` takes must never be held by a
  // thread while it calls into this reader (take, matched).
  void on_data(std::function<void()> f) {
    handler_->set(std::move(f));
    fdds::StatusMask mask = fdds::StatusMask::data_available();
    mask << fdds::StatusMask::subscription_matched();
    reader_->set_listener(handler_, mask);
  }
  // Waits for a running handler; none runs after (the service's members it uses may go next).
  void stop_handler() { handler_->set(nullptr); }
  // Takes the next sample with valid data; false when none is left. Call until false on every
  // wake-up: the data-available status is reset by a take, not by the last one.
  // `from`: the writer of the sample taken (WriterId); `source_ns`: its DDS source timestamp.
  bool take(Msg& out, std::uint64_t* receipt_ns = nullptr, WriterId* from = nullptr,
            std::uint64_t* source_ns = nullptr) {
    fdds::SampleInfo info;
    while (reader_->take_next_sample(&out, &info) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (from != nullptr) *from = writer_id(info.publication_handle);
      if (source_ns != nullptr)
        *source_ns =
            static_cast<std::uint64_t>(std::max<std::int64_t>(0, info.source_timestamp.to_ns()));
      taken_.fetch_add(1, std::memory_order_relaxed);
      if (receipt_ns != nullptr) *receipt_ns = wall_ns();
      if (deadline_.enabled()) {
        // When the sample arrived, not when the service took it (Fast DDS fills it, wall clock).
        const std::int64_t rx = info.reception_timestamp.to_ns();
        deadline_.sample(rx > 0 ? static_cast<std::uint64_t>(rx) : wall_ns());
      }
      return true;
    }
    return false;
  }
  int matched() const {
    fdds::SubscriptionMatchedStatus s;
    reader_->get_subscription_matched_status(s);
    return s.current_count;
  }
  // The writers matched now (thread-safe), and how many matched writers went away so far.
  std::vector<WriterId> matched_writers() const { return handler_->writers(); }
  std::uint64_t writers_lost() const { return handler_->lost(); }
  // Requested-deadline misses so far: periods between the samples taken, and since the last.
  std::uint64_t deadline_misses() const { return deadline_.misses(wall_ns()); }
  // As Writer::end_deadline_count.
  void end_deadline_count() { deadline_.end(wall_ns()); }
  std::uint64_t taken() const { return taken_.load(std::memory_order_relaxed); }
  // Samples of this reader's topic type that the participant could not decode (dropped by Fast
  // DDS, never taken).
  std::uint64_t undecodable() const { return decode_ != nullptr ? decode_->count() : 0; }
  fdds::DataReader* get() const { return reader_; }
  const Participant& participant() const { return *participant_; }

 private:
  Participant* participant_;
  const DecodeCounter* decode_ = nullptr;
  std::string topic_name_;
  fdds::DataReader* reader_ = nullptr;
  DataHandler* handler_ = nullptr;
  std::atomic<std::uint64_t> taken_{0};
  DeadlineMonitor deadline_;
};

using StateWriter = Writer<msg::State, msg::StatePubSubType>;
using StateReader = Reader<msg::State, msg::StatePubSubType>;
using TruthWriter = Writer<msg::Truth, msg::TruthPubSubType>;
using TruthReader = Reader<msg::Truth, msg::TruthPubSubType>;
using PlanWriter = Writer<msg::Plan, msg::PlanPubSubType>;
using PlanReader = Reader<msg::Plan, msg::PlanPubSubType>;
using CommandWriter = Writer<msg::Command, msg::CommandPubSubType>;
using CommandReader = Reader<msg::Command, msg::CommandPubSubType>;
using ResidueWriter = Writer<msg::Residue, msg::ResiduePubSubType>;
using ResidueReader = Reader<msg::Residue, msg::ResiduePubSubType>;
using BoundWriter = Writer<msg::Bound, msg::BoundPubSubType>;
using BoundReader = Reader<msg::Bound, msg::BoundPubSubType>;
using EstimateWriter = Writer<msg::Estimate, msg::EstimatePubSubType>;
using EstimateReader = Reader<msg::Estimate, msg::EstimatePubSubType>;
using GustReportWriter = Writer<msg::GustReport, msg::GustReportPubSubType>;
using GustReportReader = Reader<msg::GustReport, msg::GustReportPubSubType>;
}  // namespace gustguard::dds
