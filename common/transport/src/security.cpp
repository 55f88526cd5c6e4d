// SPDX-License-Identifier: MIT
// security_files: finds and checks the files of a --secure DIR before Cyclone sees them (the
// identity's key, certificate and CA with OpenSSL's libcrypto).
#include "fap/transport/security.hpp"

#include <dds/dds.h>
#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <string_view>
#include <system_error>

#include "fap/error.hpp"
#include "security_log.hpp"

namespace fap::transport {
namespace {

// Enough of a file to tell a PEM certificate from a key or an S/MIME document.
std::string head_of(const std::filesystem::path& file, std::size_t max) {
    std::ifstream in(file, std::ios::binary);
    std::string text(max, '\0');
    in.read(text.data(), static_cast<std::streamsize>(max));
    text.resize(static_cast<std::size_t>(in.gcount()));
    return text;
}

std::filesystem::path checked(const std::filesystem::path& dir, const char* name, const char* what,
                              const char* marker) {
    const std::filesystem::path file = dir / name;
    const std::string shown = "--secure '" + dir.string() + "': '" + file.string() + "'";
    const std::string expected = std::string(" (expected ") + what + ")";
    std::error_code ec;
    const auto status = std::filesystem::status(file, ec);
    if (!std::filesystem::exists(status)) {
        throw InputError(shown + " is missing" + expected);
    }
    if (!std::filesystem::is_regular_file(status)) {
        throw InputError(shown + " is not a regular file" + expected);
    }
    std::ifstream in(file, std::ios::binary);
    if (!in) {
        throw InputError(shown + " cannot be read (permissions?)" + expected);
    }
    if (head_of(file, 64 * 1024).find(marker) == std::string::npos) {
        throw InputError(shown + " has no '" + marker + "'" + expected);
    }
    return std::filesystem::absolute(file, ec);
}

// OpenSSL objects, freed on every path.
struct X509Free {
    void operator()(X509* x) const { X509_free(x); }
};
struct KeyFree {
    void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};
struct StoreFree {
    void operator()(X509_STORE* s) const { X509_STORE_free(s); }
};
struct StoreCtxFree {
    void operator()(X509_STORE_CTX* c) const { X509_STORE_CTX_free(c); }
};
using X509Ptr = std::unique_ptr<X509, X509Free>;
using KeyPtr = std::unique_ptr<EVP_PKEY, KeyFree>;

// OpenSSL's oldest queued error as text (and the queue emptied), for the message's tail.
std::string openssl_reason() {
    const unsigned long code = ERR_get_error();
    ERR_clear_error();
    if (code == 0) {
        return "";
    }
    const char* reason = ERR_reason_error_string(code);
    return reason != nullptr ? std::string(": ") + reason : std::string();
}

// The whole file (checked readable already).
std::string whole(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

X509Ptr read_certificate(const std::filesystem::path& dir, const std::filesystem::path& file,
                         const char* what) {
    const std::string text = whole(file);
    BIO* bio = BIO_new_mem_buf(text.data(), static_cast<int>(text.size()));
    X509Ptr cert(bio != nullptr ? PEM_read_bio_X509(bio, nullptr, nullptr, nullptr) : nullptr);
    BIO_free(bio);
    if (!cert) {
        throw InputError("--secure '" + dir.string() + "': '" + file.string() +
                         "' is not a certificate OpenSSL can read" + openssl_reason() +
                         " (expected " + what + ")");
    }
    return cert;
}

// The password callback: never asks (a protected key is an error, not a prompt).
int no_password(char* /*buf*/, int /*size*/, int /*rwflag*/, void* /*user*/) { return -1; }

// The identity's key belongs to its certificate and the certificate chains to the identity CA:
// Cyclone would otherwise create the participant and fail every handshake without a word to
// the user (a tracker publishing to nobody, a player receiving nothing).
void check_identity(const std::filesystem::path& dir, const SecurityFiles& f) {
    const X509Ptr ca = read_certificate(dir, f.identity_ca, "the identity CA's certificate, PEM");
    const X509Ptr cert = read_certificate(
            dir, f.identity,
            "this participant's identity certificate, PEM, signed by the identity CA");
    const std::string key_text = whole(f.identity_key);
    BIO* bio = BIO_new_mem_buf(key_text.data(), static_cast<int>(key_text.size()));
    const KeyPtr key(bio != nullptr ? PEM_read_bio_PrivateKey(bio, nullptr, &no_password, nullptr)
                                    : nullptr);
    BIO_free(bio);
    const std::string shown = "--secure '" + dir.string() + "': '";
    if (!key) {
        throw InputError(shown + f.identity_key.string() +
                         "' is not a private key OpenSSL can read without a password" +
                         openssl_reason() +
                         " (expected the private key of identity.pem, PEM, not "
                         "password protected)");
    }
    if (X509_check_private_key(cert.get(), key.get()) != 1) {
        ERR_clear_error();
        throw InputError(shown + f.identity_key.string() + "' is not the key of '" +
                         f.identity.string() +
                         "' (the certificate's public key differs: a key of another identity?); "
                         "expected the private key that identity.pem was made for");
    }
    const std::unique_ptr<X509_STORE, StoreFree> store(X509_STORE_new());
    const std::unique_ptr<X509_STORE_CTX, StoreCtxFree> ctx(X509_STORE_CTX_new());
    if (!store || !ctx || X509_STORE_add_cert(store.get(), ca.get()) != 1 ||
        X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr) != 1) {
        ERR_clear_error();
        throw InputError(shown + f.identity.string() + "': cannot check it against '" +
                         f.identity_ca.string() + "' (OpenSSL out of memory?)");
    }
    if (X509_verify_cert(ctx.get()) != 1) {
        const int err = X509_STORE_CTX_get_error(ctx.get());
        ERR_clear_error();
        throw InputError(shown + f.identity.string() + "' does not chain to the identity CA '" +
                         f.identity_ca.string() + "': " + X509_verify_cert_error_string(err) +
                         " (expected a certificate signed by identity_ca.pem and valid now)");
    }
}

struct RejectionLog {
    std::mutex mutex;
    std::set<std::string> guids;
    std::size_t events = 0;
};

RejectionLog& rejection_log() {
    static RejectionLog log;
    return log;
}

// Cyclone 0.10.2's own words when its security plugins refuse a remote participant
// (ddsi_security_omg.c, ddsi_handshake.c): bad identity, failed handshake, permissions not
// signed by our permissions CA or not granting the domain.
bool is_rejection(std::string_view m) {
    for (const std::string_view key :
         {"permissions from plugin", "participant permissions", "not allowed", "handshake (",
          "Could not authenticate", "validate remote identity failed", "Begin handshake",
          "Process handshake failed"}) {
        if (m.find(key) != std::string_view::npos) {
            return true;
        }
    }
    return false;
}

// The first GUID in `text`: four groups of lowercase hex digits joined by ':' (empty if none).
// (std::regex would do, but GCC 12 warns inside it under the sanitizers, and -Werror stops.)
std::string first_guid(std::string_view text) {
    const auto hex = [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); };
    for (std::size_t start = 0; start < text.size(); ++start) {
        if (!hex(text[start]) || (start > 0 && hex(text[start - 1]))) {
            continue;
        }
        std::size_t i = start;
        int groups = 0;
        while (groups < 4) {
            const std::size_t group_start = i;
            while (i < text.size() && hex(text[i])) {
                ++i;
            }
            if (i == group_start) {
                break;
            }
            ++groups;
            if (groups < 4) {
                if (i >= text.size() || text[i] != ':') {
                    break;
                }
                ++i;
            }
        }
        if (groups == 4) {
            return std::string(text.substr(start, i - start));
        }
    }
    return {};
}

// The lines of this thread a CycloneLogCapture keeps (nullptr: print them).
thread_local std::string* captured_lines = nullptr;

void on_cyclone_log(void* /*user*/, const dds_log_data_t* data) {
    const std::string_view message(data->message, data->size);
    if (captured_lines != nullptr) {
        captured_lines->append(message);
        if (message.empty() || message.back() != '\n') {
            *captured_lines += '\n';
        }
    } else {
        // Cyclone's default sink: the line as is, to stderr.
        std::fwrite(data->message - data->hdrsize, 1, data->size + data->hdrsize, stderr);
        if (data->size == 0 || data->message[data->size - 1] != '\n') {
            std::fputc('\n', stderr);  // some security messages end without one
        }
    }
    if (!is_rejection(message)) {
        return;
    }
    // The remote participant: "rguid=G" in handshake lines, else the first GUID of the line.
    const auto r = message.find("rguid=");
    const std::string guid = first_guid(message.substr(r == std::string_view::npos ? 0 : r));
    auto& log = rejection_log();
    const std::lock_guard lock(log.mutex);
    ++log.events;
    if (!guid.empty()) {
        log.guids.insert(guid);
    }
}

}  // namespace

namespace detail {

void count_security_rejections() {
    static std::once_flag once;
    std::call_once(once, [] { dds_set_log_sink(&on_cyclone_log, nullptr); });
}

CycloneLogCapture::CycloneLogCapture() : previous_(captured_lines) {
    count_security_rejections();
    captured_lines = &lines_;
}

CycloneLogCapture::~CycloneLogCapture() {
    if (active_) {
        captured_lines = previous_;
        std::fwrite(lines_.data(), 1, lines_.size(), stderr);
    }
}

std::string CycloneLogCapture::release_first_line() {
    if (active_) {
        captured_lines = previous_;
        active_ = false;
    }
    const std::size_t end = lines_.find('\n');
    return lines_.substr(0, end);
}

}  // namespace detail

SecurityRejections security_rejections() {
    auto& log = rejection_log();
    const std::lock_guard lock(log.mutex);
    return {log.guids.size(), log.events};
}

const std::string& security_dir_contents() {
    static const std::string text =
            "identity_ca.pem (identity CA certificate), identity.pem + identity_key.pem (this "
            "participant's certificate and key), permissions_ca.pem (permissions CA "
            "certificate), governance.p7s and permissions.p7s (S/MIME signed by the "
            "permissions CA); scripts/make_security.sh makes test ones";
    return text;
}

SecurityFiles security_files(const std::filesystem::path& dir) {
    std::error_code ec;
    if (dir.empty()) {
        throw InputError("--secure needs a directory, got ''");
    }
    if (!std::filesystem::exists(dir, ec)) {
        throw InputError("--secure '" + dir.string() + "': no such directory (expected " +
                         security_dir_contents() + ")");
    }
    if (!std::filesystem::is_directory(dir, ec)) {
        throw InputError("--secure '" + dir.string() + "': not a directory (expected " +
                         security_dir_contents() + ")");
    }
    constexpr const char* kCert = "-----BEGIN CERTIFICATE-----";
    constexpr const char* kSmime = "multipart/signed";
    SecurityFiles f;
    f.identity_ca = checked(dir, "identity_ca.pem", "the identity CA's certificate, PEM", kCert);
    f.identity = checked(dir, "identity.pem",
                         "this participant's identity certificate, PEM, signed by the identity CA",
                         kCert);
    f.identity_key = checked(dir, "identity_key.pem",
                             "the private key of identity.pem, PEM, not password protected",
                             "PRIVATE KEY-----");
    f.permissions_ca =
            checked(dir, "permissions_ca.pem", "the permissions CA's certificate, PEM", kCert);
    f.governance = checked(dir, "governance.p7s",
                           "the governance document, S/MIME signed by the permissions CA", kSmime);
    f.permissions = checked(
            dir, "permissions.p7s",
            "this identity's permissions document, S/MIME signed by the permissions CA", kSmime);
    check_identity(dir, f);
    return f;
}

}  // namespace fap::transport
