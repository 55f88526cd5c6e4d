// SPDX-License-Identifier: MIT
// DDS Security for a participant: the six files of a `--secure DIR` and their checks.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

namespace fap::transport {

/// The files of a `--secure DIR` (scripts/make_security.sh writes them), as absolute paths.
/// Cyclone's authentication, access-control and cryptography plugins read them when the
/// participant is created.
struct SecurityFiles {
    std::filesystem::path identity_ca;     ///< identity_ca.pem: CA that signs every identity
    std::filesystem::path identity;        ///< identity.pem: this participant's certificate
    std::filesystem::path identity_key;    ///< identity_key.pem: its private key (unencrypted)
    std::filesystem::path permissions_ca;  ///< permissions_ca.pem: signs the two documents
    std::filesystem::path governance;      ///< governance.p7s: domain rules, S/MIME signed
    std::filesystem::path permissions;     ///< permissions.p7s: this identity's grant, S/MIME
};

/// One line per file of a `--secure DIR`, for --help and error messages.
[[nodiscard]] const std::string& security_dir_contents();

/// Checks `dir` and its six files (present, readable, regular, of the expected kind: PEM
/// certificate, PEM private key, S/MIME signed document), then that identity_key.pem is the
/// private key of identity.pem and that identity.pem chains to identity_ca.pem and is valid now.
/// Throws InputError naming the file and what was expected. The documents' signatures are
/// checked later by Cyclone's plugins.
[[nodiscard]] SecurityFiles security_files(const std::filesystem::path& dir);

/// What this process's secure participants refused so far (from Cyclone's log, which still
/// goes to stderr): remote participants whose authentication or permissions failed (distinct
/// GUIDs), and every such log line (a peer retries its handshake). A participant without DDS
/// Security is never counted: Cyclone drops its discovery messages without a word; its writes
/// simply match no secure reader.
struct SecurityRejections {
    std::size_t participants = 0;
    std::size_t events = 0;
};
[[nodiscard]] SecurityRejections security_rejections();

}  // namespace fap::transport
