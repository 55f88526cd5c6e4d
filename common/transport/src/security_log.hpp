// SPDX-License-Identifier: MIT
// Internal: the Cyclone log sink that counts security rejections (security_rejections()) and
// keeps a thread's lines for it while a CycloneLogCapture lives.
#pragma once

#include <string>

namespace fap::transport::detail {

/// Routes Cyclone's log through a sink that still prints every line to stderr and counts the
/// remote participants its security plugins refuse. Idempotent; called by secure participants.
void count_security_rejections();

/// While one lives, the Cyclone log lines of this thread (e.g. what dds_create_domain says about
/// a config file) are kept instead of printed, so that an error can say it in one line.
/// Installs the sink above if it is not yet.
class CycloneLogCapture {
public:
    CycloneLogCapture();
    ~CycloneLogCapture();  ///< prints what release() did not take, as Cyclone would have
    CycloneLogCapture(const CycloneLogCapture&) = delete;
    CycloneLogCapture& operator=(const CycloneLogCapture&) = delete;

    /// Stops keeping lines and returns the first one ("" if none); the rest are dropped.
    std::string release_first_line();

private:
    std::string lines_;  ///< each with Cyclone's header, as the default sink prints them
    std::string* previous_ = nullptr;
    bool active_ = true;
};

}  // namespace fap::transport::detail
