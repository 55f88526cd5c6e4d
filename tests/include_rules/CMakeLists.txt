# SPDX-License-Identifier: MIT
# The include rules, enforced: a library sees its own src/ and the include/ of what it links, and
# nothing else. Each probe is one source file including one header, linked against one library
# (built only by the check, never by `all`); the check builds every probe and requires the
# allowed ones to compile and the forbidden ones to fail with the header not found.
set(probes)
function(include_probe name library expect header)
  set(src ${CMAKE_CURRENT_BINARY_DIR}/${name}.cpp)
  file(WRITE ${src} "#include \"${header}\"\nint main() { return 0; }\n")
  add_executable(${name} EXCLUDE_FROM_ALL ${src})
  target_link_libraries(${name} PRIVATE ${library})
  set(probes ${probes} "${name}:${expect}:${header}" PARENT_SCOPE)
endfunction()

# Allowed: a library's API through the library.
include_probe(probe_deform_api player::deform pass "player/deformer.hpp")
include_probe(probe_tracker_api tracker::core pass "tracker/face_tracker.hpp")
# Forbidden: another library's private header, or a library one does not link.
include_probe(probe_app_sees_deform_private player::app fail "neutral_face.hpp")
include_probe(probe_deform_sees_gl player::deform fail "player/offscreen_renderer.hpp")
include_probe(probe_app_sees_gl player::app fail "player/offscreen_renderer.hpp")
include_probe(probe_render_sees_lod player::render_osmesa fail "player/render_lod.hpp")
include_probe(probe_tracker_app_sees_core_private tracker::app fail "head/head_pose.hpp")
include_probe(probe_core_sees_transport fap::core fail "fap/transport/participant.hpp")
include_probe(probe_transport_private fap::transport fail "dds_entity.hpp")
include_probe(probe_tracker_core_sees_dds tracker::core fail "fap/transport/transport.hpp")
# The HTTP server is an adapter only player_app sees (privately: not main, not the core).
include_probe(probe_serve_api player::serve pass "player/live_server.hpp")
include_probe(probe_app_consumer_sees_serve player::app fail "player/live_server.hpp")
include_probe(probe_deform_sees_serve player::deform fail "player/live_server.hpp")
include_probe(probe_app_sees_serve_private player::app fail "page.hpp")
# fap_avatar is a core library: no DDS, no OSC; the bridge's adapters stay private to it.
include_probe(probe_avatar_api fap::avatar pass "fap/avatar/vmc_mapping.hpp")
include_probe(probe_avatar_sees_dds fap::avatar fail "fap/transport/transport.hpp")
include_probe(probe_avatar_sees_osc fap::avatar fail "vmc_sender.hpp")
include_probe(probe_bridge_app_private_hidden bridge::app fail "vmc_listener.hpp")
include_probe(probe_bridge_app_api bridge::app pass "bridge/bridge_app.hpp")

add_test(NAME include_rules.forbidden_headers_do_not_compile
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check.sh ${CMAKE_BINARY_DIR} ${probes})
# The probes are built in this build folder, one ninja at a time.
set_tests_properties(include_rules.forbidden_headers_do_not_compile PROPERTIES LABELS integration
                     RUN_SERIAL TRUE TIMEOUT 300)
