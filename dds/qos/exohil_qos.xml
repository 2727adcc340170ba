<?xml version="1.0" encoding="UTF-8" ?>
<!-- exohil's DDS QoS profiles (Fast DDS 2.9 XML). Loaded by exo::dds::Participant; the file can be
     replaced with EXO_DDS_QOS=path. lockstep (sensors and commands): best-effort, keep-last with
     room for a few ticks in flight; the processes make it reliable themselves: exo_sim sends a
     frame again when its answer is late and exo_controller answers a repeated frame with the
     command it already computed, so nothing is lost and nothing computed twice. Measured on 2
     cores: the sim + controller loop ran at 6.8x real time so, 4.4x with DDS's reliable protocol
     (4.7x without positive acks). realtime: the newest sample only
     (best-effort, keep-last 1). No deadline QoS: a 3 ms deadline on reader and writer raised the
     sensor -> command round trip from 30 to 163 us p50 (exo_dds_bench, 2000 samples, UDP and
     shared memory alike), a sixth of the 1 kHz period; the watchdogs are in the processes instead
     (3 ticks without a fresh sample, by tick number, which also catches stale and reordered
     samples that a deadline cannot). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>exohil_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
      <!-- exo_monitor's and exo_record's: a 4 MiB receive buffer (the most net.core.rmem_max
           allows here), 1.3 s of everything the loop publishes, for a process that does not run
           in real time. exo_record's reliable readers with the default 208 KiB (70 ms) overflowed
           while the dashboard and a Foxglove client were drawing; each loss had exo_sim and
           exo_controller send again from Fast DDS's flow-controller thread, at normal priority,
           holding the participant's send mutex, for which the loop's thread then waited in its
           own writes: with everything watching, the simulator's DDS writes took 2.27 ms p99 (one
           run, ftrace: 14,704 waits for that thread in 10 s); with 4 MiB 0.16 ms, 1 wait. -->
      <transport_descriptor>
        <transport_id>exohil_udp_monitor</transport_id>
        <type>UDPv4</type>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>exohil_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>

    <!-- discovery: 10 announcements 50 ms apart at start (Fast DDS: 5, 100 ms apart), then every
         0.25 s (3 s): a process that joins a running loop (exo_push, a restarted controller, a
         simulator started after exo_monitor) is seen within a fraction of a second. About one
         start in four here completed its match only on a periodic announcement: with them 1 s
         apart, exo_monitor missed the first 0.85-0.96 s of a run in 5 of 34 starts; 0.25 s
         apart, the first 146-202 ticks in 4 of 12 (the others from within 20 ticks). A process
         that dies (kill -9) is dropped after 5 s without news (20 s).
         exohil_participant, the one the processes use: UDPv4 only. Fast DDS's shared-memory
         transport was as fast here (exo_dds_bench) but does not survive a peer killed with
         kill -9 well: a recorder aborted in the test that kills the controller (a known
         weakness of Fast DDS's SHM segments after a crash). For the same reason every reader and
         writer has data sharing off (Fast DDS 2.9 turns it on by itself between processes of one
         host): a killed controller left a data-sharing mutex locked and the recorder aborted
         ("Interprocess mutex timeout when locking. Possible deadlock: owner died"). _udp and
         _shm: one transport each, for exo_dds_bench. -->
    <participant profile_name="exohil_participant">
      <rtps>
        <name>exohil</name>
        <userTransports><transport_id>exohil_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <initialAnnouncements>
              <count>10</count>
              <period><sec>0</sec><nanosec>50000000</nanosec></period>
            </initialAnnouncements>
            <leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>
            <leaseDuration><sec>5</sec><nanosec>0</nanosec></leaseDuration>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
    <participant profile_name="exohil_participant_monitor">
      <rtps>
        <name>exohil_monitor</name>
        <userTransports><transport_id>exohil_udp_monitor</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <initialAnnouncements>
              <count>10</count>
              <period><sec>0</sec><nanosec>50000000</nanosec></period>
            </initialAnnouncements>
            <leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>
            <leaseDuration><sec>5</sec><nanosec>0</nanosec></leaseDuration>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
    <participant profile_name="exohil_participant_recorder">
      <rtps>
        <name>exohil_recorder</name>
        <userTransports><transport_id>exohil_udp_monitor</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <initialAnnouncements>
              <count>10</count>
              <period><sec>0</sec><nanosec>50000000</nanosec></period>
            </initialAnnouncements>
            <leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>
            <leaseDuration><sec>5</sec><nanosec>0</nanosec></leaseDuration>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
    <participant profile_name="exohil_participant_udp">
      <rtps>
        <name>exohil</name>
        <builtin>
          <discovery_config>
            <initialAnnouncements>
              <count>10</count>
              <period><sec>0</sec><nanosec>50000000</nanosec></period>
            </initialAnnouncements>
            <leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>
            <leaseDuration><sec>5</sec><nanosec>0</nanosec></leaseDuration>
          </discovery_config>
        </builtin>
        <userTransports><transport_id>exohil_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
    <participant profile_name="exohil_participant_shm">
      <rtps>
        <name>exohil</name>
        <builtin>
          <discovery_config>
            <initialAnnouncements>
              <count>10</count>
              <period><sec>0</sec><nanosec>50000000</nanosec></period>
            </initialAnnouncements>
            <leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>
            <leaseDuration><sec>5</sec><nanosec>0</nanosec></leaseDuration>
          </discovery_config>
        </builtin>
        <userTransports><transport_id>exohil_shm</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <data_writer profile_name="lockstep_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="lockstep_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <data_writer profile_name="realtime_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="realtime_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- real time with DDS's own deadline check as well (the dds-deadline option of exo_sim and
         exo_controller, given to both: a reader asking for a deadline does not match a writer that
         offers none): 3 ms, the watchdogs' 3 ticks; each process reports the deadline misses of
         its reader at the end. Costs 150-170 us of each round trip (exo_dds_bench). -->
    <data_writer profile_name="realtime_deadline_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>3000000</nanosec></period></deadline>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="realtime_deadline_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>3000000</nanosec></period></deadline>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- what the recorder logs per sample (sim/poses, */timing; exo_monitor reads them too, but
         best-effort: monitor_reader below). In lockstep nothing may be lost: keep-all, and a
         writer whose reliable readers lag blocks (up to 5 s) rather than drop. In real time the
         loop never waits for a logger: keep the last 512 (0.5 s), still reliable, so a reader
         that keeps up gets every sample. Heartbeats every 20 ms: a
         reader that matched a little after the writer (discovery is not symmetric) has the first
         samples sent again while the writer still holds them. -->

    <data_writer profile_name="record_lockstep_writer">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>2048</max_samples>
          <allocated_samples>2048</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>5</sec><nanosec>0</nanosec></max_blocking_time>
        </reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_writer profile_name="record_realtime_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>512</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>512</max_samples>
          <allocated_samples>512</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="record_reader">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>16384</max_samples>
          <allocated_samples>1024</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- the same topics in batches of 25 ticks (sim/truth_log, exo/status_log: what exo_record
         reads), with the record profiles' QoS and histories sized for samples of ~30 kB: the
         lockstep writer holds 64 batches (1.6 s of the run), the real-time one the last 32 -->
    <data_writer profile_name="log_batch_lockstep_writer">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>64</max_samples>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>5</sec><nanosec>0</nanosec></max_blocking_time>
        </reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_writer profile_name="log_batch_realtime_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>32</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>32</max_samples>
          <allocated_samples>32</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="log_batch_reader">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>1024</max_samples>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- exo_monitor on every topic: every sample that arrives, kept until the monitor takes them
         (every 20 ms); best-effort also on the reliable writers of poses and timing, so
         that a monitor short of CPU loses samples (it counts them) rather than have the loop's
         processes send them again (see exohil_udp_monitor above) -->
    <data_reader profile_name="monitor_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1024</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- pushes and other events: every one arrives, also to a reader that joins late -->
    <data_writer profile_name="event_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="event_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
  </profiles>
</dds>
