// SPDX-License-Identifier: MIT
// Umbrella header for fapcast's DDS transport: participant, FAP/coded streams, face descriptions.
#pragma once

#include "fap/transport/coded_stream.hpp"
#include "fap/transport/face_description.hpp"
#include "fap/transport/fap_stream.hpp"
#include "fap/transport/participant.hpp"
#include "fap/transport/qos.hpp"
#include "fap/transport/security.hpp"
#include "fap/transport/stream_waitset.hpp"
#include "fap/transport/topic.hpp"
