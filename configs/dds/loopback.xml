<?xml version="1.0" encoding="UTF-8"?>
<!--
  dronegame's default Fast DDS profile: loopback only (docs/distributed.md).

  The participant profile every process of a distributed run loads explicitly
  (load_XML_profiles_file, after load_profiles(), so FASTRTPS_DEFAULT_PROFILES_FILE cannot
  silently replace it) and creates its participant from, by name. A profile of your own
  (swarm.dds_profile, e.g. configs/dds/two-hosts.xml) must define `dronegame.participant`; the
  QoS of the topics comes from configs/dds/qos.xml either way.

  Transport: UDPv4 bound to 127.0.0.1 only, no built-in transports (so no SHM segments in
  /dev/shm and nothing on any other interface); discovery by unicast to the initial peers on
  127.0.0.1 (multicast is never used).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>dronegame.udp.loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <!-- An initial peer without a port is announced to the three hubs only, the world, the
             monitor and the launcher (dds/node.cc puts their ports in; the launcher takes free
             participant ids, by hand they are 0, 1, 2 and planner process p is 3 + p; this
             range says the same for a program that loads the profile alone). Planners never
             discover each other (they exchange nothing directly): discovery grows with N,
             not N^2. -->
        <maxInitialPeersRange>3</maxInitialPeersRange>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="dronegame.participant">
      <rtps>
        <userTransports>
          <transport_id>dronegame.udp.loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <!-- An explicit unicast list and no multicast list: no multicast socket at all. -->
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
          <discovery_config>
            <!-- A crashed process is forgotten after 10 s; the world's own planner timeout
                 (swarm.planner_timeout_s) is what declares a planner lost. Announced every
                 3 s (three per lease): every 1 s, 100 planners' announcements kept the world's
                 discovery port behind at startup (3.8-4.2 s against 3.2-3.7 s to all matched;
                 no gain with a foreign reader on the domain; docs/performance.md). -->
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>3</sec></leaseAnnouncement>
            <initialAnnouncements>
              <count>10</count>
              <period><nanosec>200000000</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
        </builtin>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </defaultUnicastLocatorList>
      </rtps>
    </participant>

  </profiles>
</dds>
