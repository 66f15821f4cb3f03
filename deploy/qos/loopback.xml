<?xml version="1.0" encoding="UTF-8" ?>
<!-- gustguard QoS, single host: every participant stays on this machine. UDP only on 127.0.0.1
     (interface whitelist, unicast discovery to 127.0.0.1, no multicast), plus shared memory in
     the default participant profile.
     Select with FASTRTPS_DEFAULT_PROFILES_FILE=deploy/qos/loopback.xml (Fast DDS 2.9 reads that
     spelling). A service takes the default participant profile, or the one named by
     GUSTGUARD_PARTICIPANT_PROFILE (services/dds/src/participant/participant.cpp):
       gg.participant.loopback      (default) shared memory and UDP on 127.0.0.1;
       gg.participant.loopback.udp  UDP on 127.0.0.1 only.
     The two differ only in their transports (system.Qos.* checks it). Deadlines are not set
     here: they depend on the scenario's periods and the services set them from it (realtime
     clock only; architecture.md "QoS"). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>gg_udp_loopback</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>gg_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="gg.participant.loopback" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>gg_shm</transport_id>
          <transport_id>gg_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <!-- Unicast discovery on 127.0.0.1: participant ids 0..31 of the domain are probed. -->
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>2</sec></leaseAnnouncement>
            <initialAnnouncements>
              <count>10</count>
              <period><nanosec>50000000</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
        </builtin>
        <participantID>-1</participantID>
      </rtps>
    </participant>

    <!-- Without shared memory. launch.sh gives it, in realtime runs with SCHED_FIFO, to the
         logger (normal priority) and the NMPC worker (SCHED_FIFO 50, below the plant, indi and
         bound): Fast DDS's shared-memory ports are guarded by interprocess mutexes without
         priority inheritance, so a lower-priority peer preempted while holding one would stall
         the SCHED_FIFO plant. Over UDP the kernel's socket buffers sit in between. Also for a
         normal-priority monitor (gustguard-top) beside a realtime run. -->
    <participant profile_name="gg.participant.loopback.udp">
      <rtps>
        <userTransports>
          <transport_id>gg_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <!-- Unicast discovery on 127.0.0.1: participant ids 0..31 of the domain are probed. -->
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>2</sec></leaseAnnouncement>
            <initialAnnouncements>
              <count>10</count>
              <period><nanosec>50000000</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
        </builtin>
        <participantID>-1</participantID>
      </rtps>
    </participant>

    <!-- Lockstep: reliable keep-all both sides, nothing of a tick can be dropped. A writer's
         history holds samples until every reader acknowledged them. -->
    <data_writer profile_name="gg.lockstep">
      <qos>
        <reliability><kind>RELIABLE</kind>
          <max_blocking_time><sec>5</sec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <!-- No heartbeat with every sample: each one made every reliable reader answer with an
             ACKNACK that the writer's receive thread processed under the writer's lock. The
             periodic heartbeat (below) still drives acknowledgements and repairs. -->
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
      </qos>
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>20000</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>20000</max_samples_per_instance>
          <allocated_samples>200</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
        <nackResponseDelay><sec>0</sec><nanosec>0</nanosec></nackResponseDelay>
        <!-- Fast DDS 2.9 arms a nack-suppression timer for every sample it sends to a reliable
             reader; at the default 0 s the event thread wakes at once, takes the writer's lock
             and contends with the next write, a thread wake-up per sample per process
             (perf, lockstep plant). 10 ms: a NACK for a sample that is 10 ms old is still
             answered; the per-tick overhead went 0.81-1.13 -> 0.69-0.99 ms (decision 0007). -->
        <nackSupressionDuration><sec>0</sec><nanosec>10000000</nanosec></nackSupressionDuration>
      </times>
    </data_writer>
    <data_reader profile_name="gg.lockstep">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>20000</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>20000</max_samples_per_instance>
          <allocated_samples>200</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <times>
        <heartbeatResponseDelay><sec>0</sec><nanosec>0</nanosec></heartbeatResponseDelay>
      </times>
    </data_reader>

    <!-- Realtime: reliable (the logger's readers are reliable), but a writer keeps only the last
         second of a 1 kHz topic so that a slow reader can never stall the plant's clock. -->
    <data_writer profile_name="gg.realtime">
      <qos>
        <reliability><kind>RELIABLE</kind>
          <max_blocking_time><nanosec>1000000</nanosec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <!-- No heartbeat with every sample: each one made every reliable reader answer with an
             ACKNACK that the writer's receive thread processed under the writer's lock. The
             periodic heartbeat (below) still drives acknowledgements and repairs. -->
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1000</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>1000</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>1000</max_samples_per_instance>
          <allocated_samples>100</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
        <nackResponseDelay><sec>0</sec><nanosec>0</nanosec></nackResponseDelay>
        <!-- Fast DDS 2.9 arms a nack-suppression timer for every sample it sends to a reliable
             reader; at the default 0 s the event thread wakes at once, takes the writer's lock
             and contends with the next write, a thread wake-up per sample per process
             (perf, lockstep plant). 10 ms: a NACK for a sample that is 10 ms old is still
             answered; the per-tick overhead went 0.81-1.13 -> 0.69-0.99 ms (decision 0007). -->
        <nackSupressionDuration><sec>0</sec><nanosec>10000000</nanosec></nackSupressionDuration>
      </times>
    </data_writer>
    <data_reader profile_name="gg.realtime">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>200</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>200</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>200</max_samples_per_instance>
          <allocated_samples>50</allocated_samples>
        </resourceLimitsQos>
      </topic>
    </data_reader>
    <!-- Realtime readers of the control loop (state at indi and the worker, plan at indi,
         command at the plant, bound at the worker): best effort. A sample a reader misses is
         superseded within a period (the plant holds the command, indi shifts the plan, the
         filter skips a gap), and a repair by the reliable protocol would come too late to
         matter; without acknowledgements the state -> command hop is shorter
         (decision 0014). The residue stays reliable (the bound monitor's supremum must see
         every residue), and the logger's readers too. -->
    <data_reader profile_name="gg.realtime.control">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>200</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>200</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>200</max_samples_per_instance>
          <allocated_samples>50</allocated_samples>
        </resourceLimitsQos>
      </topic>
    </data_reader>


    <!-- The logger loses nothing: reliable keep-all, deep enough for a minute at 1 kHz. -->
    <data_reader profile_name="gg.logger">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>100000</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>100000</max_samples_per_instance>
          <allocated_samples>1000</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <times>
        <heartbeatResponseDelay><sec>0</sec><nanosec>0</nanosec></heartbeatResponseDelay>
      </times>
    </data_reader>

    <!-- Status: the newest sample of each service, kept for late readers (start barrier, top). -->
    <data_writer profile_name="gg.status">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="gg.status">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos></topic>
    </data_reader>

    <!-- Monitors (gustguard-top): best effort, never slows a writer down. -->
    <data_reader profile_name="gg.monitor">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>2000</depth></historyQos></topic>
    </data_reader>
  </profiles>
</dds>
