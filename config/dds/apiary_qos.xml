<?xml version="1.0" encoding="UTF-8" ?>
<!-- Apiary's DDS QoS profiles (Fast DDS 2.9 XML). The processes load this file with
     load_XML_profiles_file before creating any entity (--qos FILE or APIARY_QOS_FILE
     override it). Every topic family has one writer and one reader profile; docs/dds.md
     lists which topic uses which. Loopback-only transport (--network loopback, the
     default for the demo and the tests) is configured in code on top of
     "apiary_participant": UDPv4 on 127.0.0.1 only, unicast discovery, no multicast.
     Data sharing is OFF everywhere: with it (Fast DDS 2.9 turns it on by itself for
     bounded types such as UavState_), a state writer whose five readers (four agents and
     the planner) matched while it was writing stalled for good, every write() returning
     false, silently (reproduced: tests/dds/datasharing-repro, docs/dds.md). The SHM
     transport carries host-local data instead. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="apiary_participant">
      <rtps>
        <builtin>
          <discovery_config>
            <!-- A killed process is dropped from discovery after this lease. -->
            <leaseDuration><sec>6</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
      </rtps>
    </participant>

    <!-- Per-UAV state: frequent, only the newest matters. -->
    <data_writer profile_name="state_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos></topic>
      <qos><reliability><kind>RELIABLE</kind></reliability><durability><kind>VOLATILE</kind></durability><data_sharing><kind>OFF</kind></data_sharing></qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
    </data_writer>
    <data_reader profile_name="state_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos></topic>
      <qos><reliability><kind>RELIABLE</kind></reliability><durability><kind>VOLATILE</kind></durability><data_sharing><kind>OFF</kind></data_sharing></qos>
    </data_reader>

    <!-- Plans and planner status: the latest one reaches late joiners. -->
    <data_writer profile_name="latched_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos><reliability><kind>RELIABLE</kind></reliability><durability><kind>TRANSIENT_LOCAL</kind></durability><data_sharing><kind>OFF</kind></data_sharing></qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
    </data_writer>
    <data_reader profile_name="latched_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos><reliability><kind>RELIABLE</kind></reliability><durability><kind>TRANSIENT_LOCAL</kind></durability><data_sharing><kind>OFF</kind></data_sharing></qos>
    </data_reader>

    <!-- Agent reports: every event matters; late joiners get the recent history. -->
    <data_writer profile_name="report_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>200</depth></historyQos></topic>
      <qos><reliability><kind>RELIABLE</kind></reliability><durability><kind>TRANSIENT_LOCAL</kind></durability><data_sharing><kind>OFF</kind></data_sharing></qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
    </data_writer>
    <data_reader profile_name="report_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>200</depth></historyQos></topic>
      <qos><reliability><kind>RELIABLE</kind></reliability><durability><kind>TRANSIENT_LOCAL</kind></durability><data_sharing><kind>OFF</kind></data_sharing></qos>
    </data_reader>

    <!-- Requests, worker announcements, evaluation batches and results: reliable, not
         kept for late joiners; a fast heartbeat so a lost fragment is repaired in 0.1 s. -->
    <data_writer profile_name="work_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>256</depth></historyQos></topic>
      <qos><reliability><kind>RELIABLE</kind></reliability><durability><kind>VOLATILE</kind></durability><data_sharing><kind>OFF</kind></data_sharing></qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="work_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>256</depth></historyQos></topic>
      <qos><reliability><kind>RELIABLE</kind></reliability><durability><kind>VOLATILE</kind></durability><data_sharing><kind>OFF</kind></data_sharing></qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- The evaluation problem: reliable and kept, so a worker that starts late gets it. -->
    <data_writer profile_name="problem_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos><reliability><kind>RELIABLE</kind></reliability><durability><kind>TRANSIENT_LOCAL</kind></durability><data_sharing><kind>OFF</kind></data_sharing></qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="problem_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos><reliability><kind>RELIABLE</kind></reliability><durability><kind>TRANSIENT_LOCAL</kind></durability><data_sharing><kind>OFF</kind></data_sharing></qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
