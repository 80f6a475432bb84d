<?xml version="1.0" encoding="UTF-8"?>
<!--
  An example participant profile for a run over two hosts (docs/distributed.md, "Several hosts"):
  host A (10.0.0.1) runs the world and the monitor, host B (10.0.0.2) runs planner processes,
  each started by hand with this file as the profile and the same domain on both hosts (not
  `dronegame run`: the launcher starts every process of a run itself, on its own host). Replace
  the two addresses with yours (a process on a host that has neither refuses the file, exit 2).
  Unlike the loopback default it sends on the network interface that holds these addresses: only
  use it on a network meant for it.

  Planners announce themselves to participant ids 0..2 (world, monitor, launcher) at host A and
  never discover each other (processes started by hand take the conventional ids);
  the topics' QoS comes from configs/dds/qos.xml as always.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>dronegame.udp.hosts</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>10.0.0.1</address>
          <address>10.0.0.2</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>3</maxInitialPeersRange>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="dronegame.participant">
      <rtps>
        <userTransports>
          <transport_id>dronegame.udp.hosts</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <!-- An explicit unicast list (a locator without an address: every whitelisted address
               of the host, with the ports of the participant's id) and no multicast list: no
               multicast socket, so no IGMP join of 239.255.0.1 on the network, and announcements
               go to the initial peers and to the participants they discover, by unicast
               (tests/netns_loss_test.sh runs this file and counts multicast sent: 0). -->
          <metatrafficUnicastLocatorList>
            <locator><udpv4/></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>10.0.0.1</address></udpv4></locator>
          </initialPeersList>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>3</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
