// SPDX-License-Identifier: MIT
// StreamWaitSet: a waitset holding both readers' read conditions and event guards.
#include "fap/transport/stream_waitset.hpp"

#include "endpoint.hpp"

namespace fap::transport {

struct StreamWaitSet::Impl {
    FapReader& raw;
    CodedReader& coded;
    std::shared_ptr<detail::ParticipantState> state;
    detail::Entity waitset;
};

StreamWaitSet::StreamWaitSet(Participant& participant, FapReader& raw, CodedReader& coded)
    : impl_(std::make_unique<Impl>(
              Impl{raw, coded, detail::ParticipantAccess::state(participant), {}})) {
    impl_->waitset = detail::Entity(detail::check(
            dds_create_waitset(impl_->state->participant.get()), "dds_create_waitset"));
    detail::ReaderAccess::core(raw).attach(impl_->waitset.get());
    detail::ReaderAccess::core(coded).attach(impl_->waitset.get());
}

StreamWaitSet::~StreamWaitSet() = default;

bool StreamWaitSet::wait_for(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
        // Both are polled every time, so neither reader's events wait behind the other's.
        const bool raw_ready = detail::ReaderAccess::core(impl_->raw).poll();
        const bool coded_ready = detail::ReaderAccess::core(impl_->coded).poll();
        if (raw_ready || coded_ready) {
            return true;
        }
        const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(
                deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) {
            return false;
        }
        detail::check(dds_waitset_wait(impl_->waitset.get(), nullptr, 0, left.count()),
                      "dds_waitset_wait");
    }
}

}  // namespace fap::transport
