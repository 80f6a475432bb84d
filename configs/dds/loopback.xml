<?xml version="1.0" encoding="UTF-8"?>
<!--
  dronegame's default Fast DDS profile: loopback only (docs/distributed.md).

  Every process of a distributed run loads this file explicitly (load_XML_profiles_file, after
  load_profiles(), so FASTRTPS_DEFAULT_PROFILES_FILE cannot silently replace it) and creates its
  participant and every writer and reader by the profile names below. A profile of your own
  (swarm.dds_profile, e.g. configs/dds/two-hosts.xml) must define the same names.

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
        <!-- Initial peers are probed at participant ids 0..2 of each peer address: the world
             (0), the monitor (1) and the launcher (2); planner process p is participant 3 + p.
             Planners thus announce themselves to those three only and never discover each
             other (they exchange nothing directly): discovery grows with N, not N^2. -->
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
                 (swarm.planner_timeout_s) is what declares a planner lost. -->
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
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

    <!-- Lockstep control traffic (negotiation rounds, trajectories, commands): every sample
         matters and the sender waits for the answer, so RELIABLE; a reader is never more than
         one round behind, so a short KEEP_LAST history per instance suffices. -->
    <data_writer profile_name="dronegame.control.writer">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
        <!-- Keyed by drone: one instance per drone (the default limit is 10 instances). -->
        <resourceLimitsQos><max_samples>2000000</max_samples><max_instances>100000</max_instances><max_samples_per_instance>16</max_samples_per_instance><allocated_samples>64</allocated_samples></resourceLimitsQos>
      </topic>
      <!-- Heartbeats every 50 ms: a lost fragment is repaired, and an end-of-run flush
           (wait_for_acknowledgments) returns, without waiting the default 3 s. -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="dronegame.control.reader">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
        <!-- Keyed by drone: one instance per drone (the default limit is 10 instances). -->
        <resourceLimitsQos><max_samples>2000000</max_samples><max_instances>100000</max_instances><max_samples_per_instance>16</max_samples_per_instance><allocated_samples>64</allocated_samples></resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- Frames (world -> monitor): the monitor's record of the run must not miss one, so
         RELIABLE + KEEP_ALL; the world blocks rather than outrun a slow monitor. -->
    <data_writer profile_name="dronegame.frame.writer">
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>30</sec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos><max_samples>256</max_samples><max_instances>1</max_instances><max_samples_per_instance>256</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <!-- Heartbeats every 50 ms: a lost fragment is repaired, and an end-of-run flush
           (wait_for_acknowledgments) returns, without waiting the default 3 s. -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="dronegame.frame.reader">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos><max_samples>256</max_samples><max_instances>1</max_instances><max_samples_per_instance>256</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- Status (readiness, end of run): the latest per participant, also for late joiners. -->
    <data_writer profile_name="dronegame.status.writer">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>100000</max_samples><max_instances>100000</max_instances><max_samples_per_instance>1</max_samples_per_instance><allocated_samples>16</allocated_samples></resourceLimitsQos>
      </topic>
      <!-- Heartbeats every 50 ms: a lost fragment is repaired, and an end-of-run flush
           (wait_for_acknowledgments) returns, without waiting the default 3 s. -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="dronegame.status.reader">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>100000</max_samples><max_instances>100000</max_instances><max_samples_per_instance>1</max_samples_per_instance><allocated_samples>16</allocated_samples></resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- Progress (world -> launcher): a latest value; a missed one is replaced by the next. -->
    <data_writer profile_name="dronegame.progress.writer">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>100000</max_samples><max_instances>100000</max_instances><max_samples_per_instance>1</max_samples_per_instance><allocated_samples>16</allocated_samples></resourceLimitsQos>
      </topic>
      <!-- Heartbeats every 50 ms: a lost fragment is repaired, and an end-of-run flush
           (wait_for_acknowledgments) returns, without waiting the default 3 s. -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="dronegame.progress.reader">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>100000</max_samples><max_instances>100000</max_instances><max_samples_per_instance>1</max_samples_per_instance><allocated_samples>16</allocated_samples></resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
