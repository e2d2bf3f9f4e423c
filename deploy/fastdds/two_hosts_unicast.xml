<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS 2.9 profile for SVR on two machines on a network WITHOUT multicast, with plain
  (SIMPLE) discovery sent by unicast to fixed peers instead. As two_hosts.xml otherwise (UDPv4
  only, 8 MiB socket buffers; see that file and the sysctl drop-in). Use on both hosts with
    FASTRTPS_DEFAULT_PROFILES_FILE=/etc/svr/fastdds/two_hosts_unicast.xml   (in /etc/svr/svr.env)
  and EDIT THE TWO ADDRESSES below to the workstation's and the robot's. Tested across two
  network namespaces without a multicast route by integration_two_hosts_test.

  A peer address without a port stands for the discovery ports of participants 0 to
  maxInitialPeersRange - 1 of the domain on that host: a host runs up to 4 SVR services plus
  tools (svr topic ..., a recorder), hence 16. 127.0.0.1 finds the other participants of
  this host.

  The alternative, a discovery server (discovery_client.xml, svr-discovery-server.service),
  crashes in Fast DDS 2.9.1 once SVR participants announce their type objects
  (docs/deployment.md, "Discovery server").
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
        <maxInitialPeersRange>16</maxInitialPeersRange>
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
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>3</sec></leaseAnnouncement>
          </discovery_config>
          <initialPeersList>
            <!-- the workstation -->
            <locator><udpv4><address>192.168.1.10</address></udpv4></locator>
            <!-- the robot -->
            <locator><udpv4><address>192.168.1.20</address></udpv4></locator>
            <!-- this host's other participants -->
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
