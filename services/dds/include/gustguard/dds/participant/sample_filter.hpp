#pragma once
// A content filter for the 1 kHz topics: a reader that needs only the samples of its own ticks
// (the NMPC worker solves from sample 10k only) subscribes through a ContentFilteredTopic of class
// kEveryNthFilter, which passes a sample when seq % N == 0 or it carries the end-of-run flag.
// Every participant registers the factory (Participant's constructor), so the filter runs on the
// writer's side too: the plant does not send the other nine samples of a tick to that reader at
// all, and the reader's process is not woken for them (docs/architecture.md, "Filtered state").
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>
#include <string>

namespace gustguard::dds {

inline constexpr const char* kEveryNthFilter = "GG_EVERY_NTH";

// Registers the kEveryNthFilter factory with participant p (once per participant). Throws if
// Fast DDS refuses.
void register_sample_filters(eprosima::fastdds::dds::DomainParticipant* p);

// The ContentFilteredTopic of `related` passing every n-th sample; its name is unique in the
// participant ("<related>/every<n>"). Created on first use, then found. Throws if Fast DDS
// refuses. Supported types: those whose samples start with a Header (state, truth).
eprosima::fastdds::dds::ContentFilteredTopic* every_nth_topic(
    eprosima::fastdds::dds::DomainParticipant* p, eprosima::fastdds::dds::Topic* related, long n);

// The filter's decision, exposed for tests.
bool every_nth_passes(long long seq, unsigned long flags, long n);

// The factory register_sample_filters() registers (the fuzz target drives it without a
// participant).
eprosima::fastdds::dds::IContentFilterFactory& sample_filter_factory();

}  // namespace gustguard::dds
