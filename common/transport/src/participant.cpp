// SPDX-License-Identifier: MIT
// Participant: picks the Cyclone configuration (file, CYCLONEDDS_URI or built-in loopback) once.
#include "fap/transport/participant.hpp"

#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <system_error>
#include <utility>

#include "dds_util.hpp"
#include "fap/error.hpp"

namespace fap::transport {

const std::string& default_loopback_config() {
    // build-stack.md §3, verified to send nothing on other interfaces. 100 participant indices
    // (ports 7410 + 2*i) let 64+ players share one host; each index costs one SPDP unicast
    // probe per participant and discovery round, which is negligible on lo.
    static const std::string xml =
            "<CycloneDDS xmlns=\"https://cdds.io/config\"><Domain id=\"any\">"
            "<General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
            "<AllowMulticast>false</AllowMulticast></General>"
            "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
            "<MaxAutoParticipantIndex>99</MaxAutoParticipantIndex>"
            "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
            "</Domain></CycloneDDS>";
    return xml;
}

namespace detail {
namespace {

// Cyclone has one configuration per domain per process. The first Participant of a domain
// creates it (dds_create_domain) and the last one deletes it.
struct DomainEntry {
    ConfigSource source = ConfigSource::BuiltinLoopback;
    std::string config;  // what was passed to dds_create_domain, or the CYCLONEDDS_URI value
    Entity domain;       // 0 when Cyclone created it implicitly from CYCLONEDDS_URI
    int participants = 0;
};

std::mutex registry_mutex;
std::map<std::uint32_t, DomainEntry>& registry() {
    static std::map<std::uint32_t, DomainEntry> domains;
    return domains;
}

const char* source_name(ConfigSource source) {
    switch (source) {
        case ConfigSource::BuiltinLoopback:
            return "the built-in loopback config";
        case ConfigSource::ConfigFile:
            return "a config file";
        case ConfigSource::Environment:
            return "CYCLONEDDS_URI";
    }
    return "?";
}

std::string file_config(const std::filesystem::path& file) {
    std::error_code ec;
    const auto absolute = std::filesystem::absolute(file, ec);
    std::ifstream in(file);
    if (ec || !in || std::filesystem::is_directory(file, ec)) {
        throw InputError("--dds-config '" + file.string() +
                         "': cannot read it (expected a Cyclone DDS XML file)");
    }
    const std::string path = absolute.string();
    if (path.find(',') != std::string::npos) {
        // Cyclone splits its config string at commas.
        throw InputError("--dds-config '" + path + "': the path must not contain ','");
    }
    return "file://" + path;
}

}  // namespace

ParticipantState::ParticipantState(std::uint32_t domain, ConfigSource source,
                                   Entity participant_handle)
    : domain_id(domain), config_source(source), participant(std::move(participant_handle)) {}

ParticipantState::~ParticipantState() {
    participant.reset();
    const std::lock_guard lock(registry_mutex);
    auto it = registry().find(domain_id);
    if (it != registry().end() && --it->second.participants <= 0) {
        registry().erase(it);  // deletes the domain entity we created
    }
}

std::shared_ptr<ParticipantState> ParticipantAccess::state(Participant& participant) {
    FAP_REQUIRE(participant.state_ != nullptr, "use of a moved-from Participant");
    return participant.state_;
}

}  // namespace detail

Participant::Participant(std::uint32_t domain_id,
                         std::optional<std::filesystem::path> config_file) {
    using detail::DomainEntry;
    if (domain_id > 230) {
        throw InputError("--domain " + std::to_string(domain_id) +
                         ": expected a DDS domain id in 0..230");
    }
    ConfigSource source = ConfigSource::BuiltinLoopback;
    std::string config = default_loopback_config();
    const char* env = std::getenv("CYCLONEDDS_URI");
    if (config_file) {
        source = ConfigSource::ConfigFile;
        config = detail::file_config(*config_file);
    } else if (env != nullptr && *env != '\0') {
        source = ConfigSource::Environment;
        config = env;
    }

    const std::lock_guard lock(detail::registry_mutex);
    auto& domains = detail::registry();
    auto it = domains.find(domain_id);
    if (it == domains.end()) {
        DomainEntry entry;
        entry.source = source;
        entry.config = config;
        if (source != ConfigSource::Environment) {
            entry.domain =
                    detail::Entity(detail::check(dds_create_domain(domain_id, config.c_str()),
                                                 "dds_create_domain(" + std::to_string(domain_id) +
                                                         ") with " + detail::source_name(source)));
        }
        it = domains.emplace(domain_id, std::move(entry)).first;
    } else if (it->second.source != source || it->second.config != config) {
        throw TransportError(
                "domain " + std::to_string(domain_id) + " is already configured from " +
                        detail::source_name(it->second.source) +
                        " in this process; cannot join it with " + detail::source_name(source),
                DDS_RETCODE_PRECONDITION_NOT_MET);
    }

    const dds_entity_t handle = dds_create_participant(domain_id, nullptr, nullptr);
    if (handle < 0) {
        if (it->second.participants == 0) {
            domains.erase(it);
        }
        detail::check(handle, "dds_create_participant(domain " + std::to_string(domain_id) +
                                      ") (see Cyclone's log; too many participants on this "
                                      "host exhaust the participant indices)");
    }
    ++it->second.participants;
    state_ = std::make_shared<detail::ParticipantState>(domain_id, source, detail::Entity(handle));
}

Participant::~Participant() = default;
Participant::Participant(Participant&&) noexcept = default;
Participant& Participant::operator=(Participant&&) noexcept = default;

std::uint32_t Participant::domain_id() const {
    FAP_REQUIRE(state_ != nullptr, "use of a moved-from Participant");
    return state_->domain_id;
}

ConfigSource Participant::config_source() const {
    FAP_REQUIRE(state_ != nullptr, "use of a moved-from Participant");
    return state_->config_source;
}

}  // namespace fap::transport
