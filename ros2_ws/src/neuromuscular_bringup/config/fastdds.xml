<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS profile of every process nmloop starts (FASTRTPS_DEFAULT_PROFILES_FILE, unless you
  set your own). Timing only: QoS policies stay the nodes' own (reliable, transient local,
  depth 2000), traffic stays on loopback (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST).

  Fast DDS 2.14's defaults are for networks: a reliable writer repeats its heartbeat every 3 s,
  so a sample written before its reader was matched waits up to 3 s for it; participants
  announce themselves 5 times 100 ms apart, then every 3 s. A graph's nodes start within a
  second or two of each other on one machine, and each of those waits held its start.
  Measured (forearm case 1, 0.02 s of simulation, 6 runs each, 2-core machine): 5.9 s per run
  with the defaults, 4.35 s with the 100 ms heartbeat alone, 4.25 s with both settings below.
-->
<profiles xmlns="http://www.eprosima.com">
  <participant profile_name="nmloop_participant" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <initialAnnouncements>
            <count>10</count>
            <period><sec>0</sec><nanosec>100000000</nanosec></period>
          </initialAnnouncements>
          <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
  <data_writer profile_name="nmloop_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
    </times>
  </data_writer>
</profiles>
