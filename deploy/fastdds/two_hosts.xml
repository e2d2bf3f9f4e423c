<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS 2.9 profile for SVR on two machines on a LAN with multicast (robot: sensor gateway
  and policy; workstation: colocation, virtual world, synthesis, recorder). Use on both with
    FASTRTPS_DEFAULT_PROFILES_FILE=/etc/svr/fastdds/two_hosts.xml   (set in /etc/svr/svr.env)
  Tested across two network namespaces by integration_two_hosts_test.

  UDPv4 only: the samples that matter cross the wire anyway, and a shared-memory transport
  would let processes that share /dev/shm but not a network (network namespaces, containers)
  bypass the link. Processes on the same host talk over loopback UDP.

  Large samples (lidar clouds ~1 MiB, camera images ~230 KiB): socket buffers of 8 MiB hold a
  few of them in flight, so a burst of fragments is not dropped before the reader drains it.
  The kernel caps them at net.core.rmem_max / wmem_max: install deploy/sysctl/60-svr-fastdds.conf.
  Datagrams stay at the 64 KiB UDP maximum (maxMessageSize 65500); IP fragments them.

  Sensor streams are best effort already (the sensor QoS class in common/dds/src/qos.cpp).
  They are not overridden here: an "svr_sensor_writer" / "svr_sensor_reader" profile replaces
  the whole QoS of every sensor topic (depth and deadline included), not only reliability.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>svr_lan_udp</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>8388608</sendBufferSize>
        <receiveBufferSize>8388608</receiveBufferSize>
        <maxMessageSize>65500</maxMessageSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="svr_participant">
      <rtps>
        <userTransports>
          <transport_id>svr_lan_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <sendSocketBufferSize>8388608</sendSocketBufferSize>
        <listenSocketBufferSize>8388608</listenSocketBufferSize>
        <builtin>
          <discovery_config>
            <!-- A robot that drops off the network for longer than this is forgotten; it is
                 found again by the next announcement (every 3 s) once it is back. -->
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>3</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
