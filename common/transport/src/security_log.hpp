// SPDX-License-Identifier: MIT
// Internal: the Cyclone log sink that counts security rejections (security_rejections()).
#pragma once

namespace fap::transport::detail {

/// Routes Cyclone's log through a sink that still prints every line to stderr and counts the
/// remote participants its security plugins refuse. Idempotent; called by secure participants.
void count_security_rejections();

}  // namespace fap::transport::detail
