<?xml version="1.0" encoding="UTF-8"?>
<!--
  dronegame's QoS per topic (docs/distributed.md): every writer and reader of every process is
  created from one of these profiles by name. Always loaded (from share/dronegame/dds/ next to the
  binaries), whatever participant profile swarm.dds_profile names.

  Every history's payloads are DYNAMIC_REUSABLE: allocated as samples come, at their size, and
  reused. PREALLOCATED_WITH_REALLOC allocated each endpoint's allocated_samples payloads at once,
  each of the type's largest size (every sequence at its 100-element default bound: 168 kB for a
  Negotiation, 894 kB for a Trajectories): blocks glibc maps one by one, mostly never touched,
  that every process mapped at its start and unmapped at its end (on this host a page-table
  change is a hypervisor call: libc's sysmalloc_mmap and the kernel's pvm_* calls were most of a
  short run's planner samples). The main job: 29.9-32.7 against 31.6-34.5 CPU s, startup
  5.8-6.6 against 6.5-7.3 s (medians of three A/B passes of three pairs; the same trajectories;
  docs/performance.md, "What Fast DDS's round trips cost alone").
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- Lockstep control traffic (negotiation rounds, trajectories, commands): BEST_EFFORT, and
         the protocol repairs what is lost. Every message of the world to a planner process is
         answered by one sample, so the world writes a message again to a process whose answer
         has not come within 100 ms, then 200 ms, and so on up to 1.6 s between repeats, and a
         planner process answers a repeat of its last message with its last answer again
         (dds/include/dronegame/dds/protocol.h kResendAfter_s, docs/distributed.md
         "Repairs"). Fast DDS's reliable writers cost more than the work of a period: the main
         job (100 planner processes) took 31.6 s wall and 55.9 CPU s with them, 23.1 s and 38.8
         CPU s best effort with the repairs (medians of three, the same hour), the same
         trajectories (docs/performance.md, "Best-effort control topics"). A reader is never more
         than one round behind, so a short KEEP_LAST history per instance suffices. -->
    <data_writer profile_name="dronegame.control.writer">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
        <!-- Keyed: one instance per planner process (Trajectories, Commands) or per drone
             (the default limit is 10 instances). -->
        <resourceLimitsQos><max_samples>2000000</max_samples><max_instances>100000</max_instances><max_samples_per_instance>16</max_samples_per_instance><allocated_samples>64</allocated_samples></resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="dronegame.control.reader">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
        <!-- Keyed: one instance per planner process (Trajectories, Commands) or per drone
             (the default limit is 10 instances). -->
        <resourceLimitsQos><max_samples>2000000</max_samples><max_instances>100000</max_instances><max_samples_per_instance>16</max_samples_per_instance><allocated_samples>64</allocated_samples></resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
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
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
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
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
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
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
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
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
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
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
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
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <!-- The plan feed (planners -> monitor): best effort, one sample per planner process and
         control period with its drones' plans; a lost sample is gone (the monitor counts the
         plans: its measured loss). -->
    <data_writer profile_name="dronegame.feed.writer">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos><max_samples>400000</max_samples><max_instances>100000</max_instances><max_samples_per_instance>4</max_samples_per_instance><allocated_samples>64</allocated_samples></resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="dronegame.feed.reader">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos><max_samples>400000</max_samples><max_instances>100000</max_instances><max_samples_per_instance>4</max_samples_per_instance><allocated_samples>64</allocated_samples></resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
