// SPDX-License-Identifier: MIT
// TopicWriter / TopicReader over the shared endpoint cores. Each topic's .cpp specialises Wire
// (its DDS type, topic name, QoS and conversions) and instantiates both templates for it.
#pragma once

#include <deque>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "endpoint.hpp"
#include "fap/error.hpp"
#include "fap/transport/topic.hpp"

namespace fap::transport::detail {

/// The wire of `Topic`:
///   Sample          the idlc-generated C type; its `face_id` field is the key
///   WriterState     what a writer keeps between publishes (value-initialised)
///   kName           the topic name (qos.hpp); descriptor() its generated type descriptor
///   kFaceIdRole     how a bad writer face id is named
///   writer_qos(const WriterOptions&), reader_qos(Delivery)
///   write(const WriterCore&, const std::string& face_id, WriterState&, const Published&):
///                   false when held back and dropped; where !kDropsWhenBlocked it throws then
///   from_sample(const Sample&): std::optional<Received> (nullopt: malformed), or Received
///                   throwing InputError where kThrowsOnMalformed
/// Every member of the templates must compile for every topic, those a topic's traits rule out
/// included: clang 14 instantiates them all in an explicit instantiation.
template <class Topic>
struct Wire;

}  // namespace fap::transport::detail

namespace fap::transport {

template <class Topic>
struct TopicWriter<Topic>::Impl {
    using Wire = detail::Wire<Topic>;

    Impl(Participant& participant, std::string id, const WriterOptions& options)
        : face_id(std::move(id)),
          core(participant, Wire::descriptor(), Wire::kName, Wire::writer_qos(options)) {}

    std::string face_id;
    detail::WriterCore core;
    typename Wire::WriterState state{};
};

template <class Topic>
TopicWriter<Topic>::TopicWriter(Participant& participant, std::string face_id,
                                WriterOptions options) requires Topic::kWriterPerFace {
    detail::validate_face_id(face_id, detail::Wire<Topic>::kFaceIdRole);
    impl_ = std::make_unique<Impl>(participant, std::move(face_id), options);
}

template <class Topic>
TopicWriter<Topic>::TopicWriter(Participant& participant) requires(!Topic::kWriterPerFace)
    : impl_(std::make_unique<Impl>(participant, std::string(), WriterOptions{})) {}

template <class Topic>
TopicWriter<Topic>::~TopicWriter() = default;
template <class Topic>
TopicWriter<Topic>::TopicWriter(TopicWriter&&) noexcept = default;
template <class Topic>
TopicWriter<Topic>& TopicWriter<Topic>::operator=(TopicWriter&&) noexcept = default;

template <class Topic>
bool TopicWriter<Topic>::publish(const Published& value) requires Topic::kDropsWhenBlocked {
    return Impl::Wire::write(impl_->core, impl_->face_id, impl_->state, value);
}

template <class Topic>
void TopicWriter<Topic>::publish(const Published& value) requires(!Topic::kDropsWhenBlocked) {
    (void)Impl::Wire::write(impl_->core, impl_->face_id, impl_->state, value);
}

template <class Topic>
int TopicWriter<Topic>::matched_readers() const {
    return detail::matched_readers(impl_->core.writer.get());
}

template <class Topic>
std::uint64_t TopicWriter<Topic>::readers_matched_total() const {
    return detail::readers_matched_total(impl_->core.writer.get());
}

template <class Topic>
bool TopicWriter<Topic>::wait_for_readers(int count, std::chrono::milliseconds timeout) const {
    return detail::wait_for_matched_readers(impl_->core.writer.get(), count, timeout);
}

template <class Topic>
const std::string& TopicWriter<Topic>::face_id() const requires Topic::kWriterPerFace {
    return impl_->face_id;
}

template <class Topic>
struct TopicReader<Topic>::Impl {
    using Wire = detail::Wire<Topic>;
    using Sample = typename Wire::Sample;
    // Converted on arrival. Where malformed samples throw, one keeps its error message, thrown
    // in order by take().
    using Entry = std::conditional_t<Topic::kThrowsOnMalformed, std::variant<Received, std::string>,
                                     Received>;

    Impl(Participant& participant, ReaderOptions options)
        : core(
                  participant, Wire::descriptor(), Wire::kName, Wire::reader_qos(options.delivery),
                  std::move(options),
                  [](const void* s) {
                      return detail::face_id_of(static_cast<const Sample*>(s)->face_id);
                  },
                  [this](const void* s) { receive(*static_cast<const Sample*>(s)); },
                  [this] { return !queue.empty(); }) {}

    void receive(const Sample& sample) {
        if constexpr (Topic::kThrowsOnMalformed) {
            try {
                queue.emplace_back(Wire::from_sample(sample));
            } catch (const InputError& e) {
                queue.emplace_back(std::string(e.what()));
            }
        } else if (auto value = Wire::from_sample(sample)) {
            queue.push_back(std::move(*value));
        } else {
            ++malformed;
        }
    }

    detail::ReaderCore core;
    std::deque<Entry> queue;
    std::uint64_t malformed = 0;
};

template <class Topic>
TopicReader<Topic>::TopicReader(Participant& participant, ReaderOptions options)
    : impl_(std::make_unique<Impl>(participant, std::move(options))) {}
template <class Topic>
TopicReader<Topic>::~TopicReader() = default;
template <class Topic>
TopicReader<Topic>::TopicReader(TopicReader&&) noexcept = default;
template <class Topic>
TopicReader<Topic>& TopicReader<Topic>::operator=(TopicReader&&) noexcept = default;

template <class Topic>
bool TopicReader<Topic>::wait_for(std::chrono::milliseconds timeout) {
    return impl_->core.wait_for(timeout);
}

template <class Topic>
auto TopicReader<Topic>::take(std::size_t max_samples) -> std::vector<Received> {
    impl_->core.pump();
    auto& queue = impl_->queue;
    if constexpr (!Topic::kThrowsOnMalformed) {
        return detail::take_front(queue, max_samples);
    } else {
        std::vector<Received> out;
        while (!queue.empty() && out.size() < max_samples) {
            if (auto* error = std::get_if<std::string>(&queue.front())) {
                if (!out.empty()) {
                    break;  // return the good ones first; the next call throws
                }
                const std::string message = std::move(*error);
                queue.pop_front();
                throw InputError(message);
            }
            out.push_back(std::move(std::get<Received>(queue.front())));
            queue.pop_front();
        }
        return out;
    }
}

template <class Topic>
std::vector<std::string> TopicReader<Topic>::faces_gone() {
    return impl_->core.faces_gone();
}

template <class Topic>
WriterLiveliness TopicReader<Topic>::liveliness() {
    return impl_->core.liveliness();
}

template <class Topic>
std::vector<std::string> TopicReader<Topic>::faces_with_several_writers() {
    return impl_->core.faces_with_several_writers();
}

template <class Topic>
std::uint64_t TopicReader<Topic>::malformed_samples() const requires(!Topic::kThrowsOnMalformed) {
    return impl_->malformed;
}

template <class Topic>
detail::ReaderCore& TopicReader<Topic>::core() {
    return impl_->core;
}

}  // namespace fap::transport
