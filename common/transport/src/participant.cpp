// SPDX-License-Identifier: MIT
// Participant: picks the Cyclone configuration (file, CYCLONEDDS_URI or built-in loopback) once.
#include "fap/transport/participant.hpp"

#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <system_error>
#include <utility>

#include "dds_entity.hpp"
#include "fap/error.hpp"
#include "fap/transport/security.hpp"
#include "security_log.hpp"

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
    std::string config;      // what was passed to dds_create_domain, or the CYCLONEDDS_URI value
    std::string secure_dir;  // empty: no DDS Security
    Entity domain;           // 0 when Cyclone created it implicitly from CYCLONEDDS_URI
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

// The participant QoS that loads Cyclone's three security plugins with the files of a
// --secure DIR (DDS Security 1.1 property names, dds_security_api_defs.h). Debian's libddsc
// finds the plugins in its own library directory by these names.
Qos security_qos(const SecurityFiles& files) {
    const auto file = [](const std::filesystem::path& p) { return "file:" + p.string(); };
    // Each plugin: its library, then its init and finalize functions.
    const std::pair<std::string, std::string> props[] = {
            {"auth.library.path", "dds_security_auth"},
            {"auth.library.init", "init_authentication"},
            {"auth.library.finalize", "finalize_authentication"},
            {"auth.identity_ca", file(files.identity_ca)},
            {"auth.identity_certificate", file(files.identity)},
            {"auth.private_key", file(files.identity_key)},
            {"access.library.path", "dds_security_ac"},
            {"access.library.init", "init_access_control"},
            {"access.library.finalize", "finalize_access_control"},
            {"access.permissions_ca", file(files.permissions_ca)},
            {"access.governance", file(files.governance)},
            {"access.permissions", file(files.permissions)},
            {"crypto.library.path", "dds_security_crypto"},
            {"crypto.library.init", "init_crypto"},
            {"crypto.library.finalize", "finalize_crypto"},
    };
    Qos qos(dds_create_qos());
    for (const auto& [name, value] : props) {
        dds_qset_prop(qos.get(), ("dds.sec." + name).c_str(), value.c_str());
    }
    return qos;
}

}  // namespace

ParticipantState::ParticipantState(std::uint32_t domain, ConfigSource source, bool is_secure,
                                   Entity participant_handle)
    : domain_id(domain),
      config_source(source),
      secure(is_secure),
      participant(std::move(participant_handle)) {}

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

Participant::Participant(std::uint32_t domain_id, std::optional<std::filesystem::path> config_file,
                         std::optional<std::filesystem::path> secure_dir) {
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
    std::optional<SecurityFiles> security;
    std::string secure_name;
    if (secure_dir) {
        security = security_files(*secure_dir);
        secure_name = secure_dir->string();
        detail::count_security_rejections();
    }

    const std::lock_guard lock(detail::registry_mutex);
    auto& domains = detail::registry();
    auto it = domains.find(domain_id);
    if (it == domains.end()) {
        DomainEntry entry;
        entry.source = source;
        entry.config = config;
        entry.secure_dir = secure_name;
        if (source != ConfigSource::Environment) {
            // What Cyclone says about a bad config goes into the error, not before it.
            detail::CycloneLogCapture cyclone_says;
            const dds_entity_t domain = dds_create_domain(domain_id, config.c_str());
            if (domain < 0) {
                const std::string said = cyclone_says.release_first_line();
                throw TransportError(
                        "dds_create_domain(" + std::to_string(domain_id) + ") with " +
                                detail::source_name(source) +
                                (config_file ? " '" + config_file->string() + "'" : std::string()) +
                                ": " + dds_strretcode(domain) +
                                (said.empty() ? std::string() : "; Cyclone DDS: " + said),
                        domain);
            }
            entry.domain = detail::Entity(domain);
        }
        it = domains.emplace(domain_id, std::move(entry)).first;
    } else if (it->second.source != source || it->second.config != config) {
        throw TransportError(
                "domain " + std::to_string(domain_id) + " is already configured from " +
                        detail::source_name(it->second.source) +
                        " in this process; cannot join it with " + detail::source_name(source),
                DDS_RETCODE_PRECONDITION_NOT_MET);
    } else if (it->second.secure_dir != secure_name) {
        // Cyclone keeps one set of security plugins per domain; one process, one policy.
        throw TransportError("domain " + std::to_string(domain_id) +
                                     " already has a participant in this process with " +
                                     (it->second.secure_dir.empty()
                                              ? std::string("no --secure")
                                              : "--secure '" + it->second.secure_dir + "'") +
                                     "; cannot join it with " +
                                     (secure_name.empty() ? std::string("no --secure")
                                                          : "--secure '" + secure_name + "'"),
                             DDS_RETCODE_PRECONDITION_NOT_MET);
    }

    const detail::Qos qos = security ? detail::security_qos(*security) : detail::Qos();
    const dds_entity_t handle = dds_create_participant(domain_id, qos.get(), nullptr);
    if (handle < 0) {
        if (it->second.participants == 0) {
            domains.erase(it);
        }
        detail::check(handle,
                      "dds_create_participant(domain " + std::to_string(domain_id) + ")" +
                              (security ? " with --secure '" + secure_name +
                                                  "' (Cyclone's log above says which file its "
                                                  "security plugins rejected: e.g. a "
                                                  "certificate not signed by identity_ca.pem, a "
                                                  "document not signed by permissions_ca.pem, "
                                                  "no grant for this identity)"
                                        : std::string(" (see Cyclone's log; too many "
                                                      "participants on this host exhaust the "
                                                      "participant indices)")));
    }
    ++it->second.participants;
    state_ = std::make_shared<detail::ParticipantState>(domain_id, source, security.has_value(),
                                                        detail::Entity(handle));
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

bool Participant::secure() const {
    FAP_REQUIRE(state_ != nullptr, "use of a moved-from Participant");
    return state_->secure;
}

}  // namespace fap::transport
