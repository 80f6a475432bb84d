<?xml version="1.0" encoding="UTF-8"?>
<!--
  The participant profile of docker/compose.yaml: every container announces itself to the world
  (172.28.0.10) and the monitor (172.28.0.11) at participant ids 0..2; planners never discover
  each other. Each container has a network namespace of its own, so the traffic stays on the
  compose bridge network. Topic QoS: configs/dds/qos.xml, as always.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>dronegame.udp.compose</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>3</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="dronegame.participant">
      <rtps>
        <userTransports>
          <transport_id>dronegame.udp.compose</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <!-- Unicast only (as configs/dds/two-hosts.xml): a locator without an address is
               every address of the container, and with no multicast list there is no
               multicast socket and no IGMP join. -->
          <metatrafficUnicastLocatorList>
            <locator><udpv4/></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>172.28.0.10</address></udpv4></locator>
            <locator><udpv4><address>172.28.0.11</address></udpv4></locator>
          </initialPeersList>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
