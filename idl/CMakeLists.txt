# SPDX-License-Identifier: MIT
# DDS topic types: idlc turns fapcast.idl into C in the build tree; only fap_transport links it.
idlc_generate(TARGET fap_idl_generated FILES fapcast.idl WARNINGS no-implicit-extensibility)

# A real static library around the generated C, so it is compiled once, without fap_warnings
# (idlc_generate's INTERFACE sources would otherwise be compiled with each consumer's flags).
get_target_property(fap_idl_sources fap_idl_generated INTERFACE_SOURCES)
get_target_property(fap_idl_include fap_idl_generated INTERFACE_INCLUDE_DIRECTORIES)
add_library(fap_idl STATIC ${fap_idl_sources})
target_include_directories(fap_idl PUBLIC ${fap_idl_include})
target_link_libraries(fap_idl PUBLIC CycloneDDS::ddsc PRIVATE fap_sanitize)
