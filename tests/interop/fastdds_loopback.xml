<?xml version="1.0" encoding="UTF-8"?>
<!-- SPDX-License-Identifier: MIT -->
<!-- Loopback-only, unicast-only eProsima Fast DDS 2.x participant: the counterpart of
     tests/data/cyclonedds_loopback.xml for another vendor (tests/interop). One UDPv4 transport
     bound to 127.0.0.1 only, no shared memory, no multicast: SPDP goes to the initial peer
     127.0.0.1 at the ports of participant ids 0..31 of the domain (7400 + 250 d + 10 + 2 i), where
     Cyclone's ParticipantIndex auto participants listen, and Cyclone's Peer 127.0.0.1 probes the
     same ports, so each side finds the other by unicast. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>fapcast_loopback_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="fapcast_loopback" is_default_profile="true">
      <rtps>
        <name>fapcast_interop</name>
        <userTransports><transport_id>fapcast_loopback_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
