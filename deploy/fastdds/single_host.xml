<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS 2.9 profiles for all SVR processes on one machine. Use with
    export FASTRTPS_DEFAULT_PROFILES_FILE=/path/to/single_host.xml
  (Fast DDS 2.9 ignores the 3.x name FASTDDS_DEFAULT_PROFILES_FILE.)
  "svr_participant" replaces the participant QoS an SVR node builds in code; this one
  spells out the code's default: shared memory sized for megabyte samples (the 512 KiB
  default segment drops large clouds), plus UDPv4 so tools on other hosts still see us.
  "svr_<class>_writer"/"svr_<class>_reader" (class = sensor, state, static) would replace
  one QoS class; none is overridden here.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>svr_shm</transport_id>
        <type>SHM</type>
        <segment_size>16777216</segment_size>
        <maxMessageSize>4194304</maxMessageSize>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>svr_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="svr_participant">
      <rtps>
        <userTransports>
          <transport_id>svr_shm</transport_id>
          <transport_id>svr_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
