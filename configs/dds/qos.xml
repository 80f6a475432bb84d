<?xml version="1.0" encoding="UTF-8"?>
<!--
  dronegame's QoS per topic (docs/distributed.md): every writer and reader of every process is
  created from one of these profiles by name. Always loaded (from share/dronegame/dds/ next to the
  binaries), whatever participant profile swarm.dds_profile names.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- Lockstep control traffic (negotiation rounds, trajectories, commands): every
         sample matters and the sender waits for the answer, so RELIABLE; a reader is never more
         than one round behind, so a short KEEP_LAST history per instance suffices.
         No positive acknowledgements: a reader answers a heartbeat only with what it misses
         (a NACK), and a writer keeps every sample 10 s for such repairs (far longer than the
         100 ms heartbeat that reveals a loss), then counts it delivered: 12% fewer UDP
         datagrams in the main job (docs/performance.md). A writer without positive
         acknowledgements does not match a reader that sends them (Fast DDS refuses it); the
         other way round it does. Every such sample has one reader that waits for it (a planner
         its negotiation, the world the trajectories and commands of a round), so none is left
         unrepaired when its writer exits: a planner exits only after `end`, when the world
         has all its commands (the monitor gets what it records of them in the frames). -->
    <data_writer profile_name="dronegame.control.writer">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
        <disablePositiveAcks><enabled>true</enabled><duration><sec>10</sec></duration></disablePositiveAcks>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
        <!-- Keyed: one instance per planner process (Trajectories, Commands) or per drone
             (the default limit is 10 instances). -->
        <resourceLimitsQos><max_samples>2000000</max_samples><max_instances>100000</max_instances><max_samples_per_instance>16</max_samples_per_instance><allocated_samples>64</allocated_samples></resourceLimitsQos>
      </topic>
      <!-- Heartbeats every 100 ms: what a reader misses is repaired within that (it NACKs only
           on a heartbeat), without waiting the default 3 s. A writer heartbeats while it keeps
           samples (10 s, above), i.e. always: every 50 ms made a quarter of the main job's UDP
           datagrams; 100 ms: 460-470 k against 550-620 k, 38-45 against 44-45 CPU s; 250 ms
           cut more but made tests/netns_loss_test.sh (20% loss) 120 s against 41 s
           (docs/performance.md).
           NACK suppression 50 ms (Fast DDS's default is 0): a reader proxy's timer is then
           started by the first sample sent to it in 50 ms, not by every sample, and the
           writer's event thread (which sorts all its timers after each one that fires) wakes
           once for them. The world's CPU in the main job 8.2 / 9.5 against 11.3 / 11.2 s
           (medians of `BEFORE=... N=3 bash bench/distributed_ab.sh`, twice); the price is a
           repair: a NACK for a sample sent less than 50 ms before is ignored and the next
           heartbeat's repeats it, so tests/netns_loss_test.sh (20% loss) took 59 s against 48 s
           (docs/performance.md). -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod><nackSupressionDuration><sec>0</sec><nanosec>50000000</nanosec></nackSupressionDuration></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="dronegame.control.reader">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
        <disablePositiveAcks><enabled>true</enabled><duration><sec>10</sec></duration></disablePositiveAcks>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
        <!-- Keyed: one instance per planner process (Trajectories, Commands) or per drone
             (the default limit is 10 instances). -->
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
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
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
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
