<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS 2.9 profile for SVR on networks without multicast (Wi-Fi access points that drop
  it, VPNs, cloud networks): every participant is a client of one discovery server, run by
  svr-discovery-server.service (`fastdds discovery`) on the workstation. Use on every host
    FASTRTPS_DEFAULT_PROFILES_FILE=/etc/svr/fastdds/discovery_client.xml   (in /etc/svr/svr.env)
  and EDIT THE ADDRESS below to the server's (the workstation's LAN address); the port and the
  server id (the 00 in the prefix) must match /etc/svr/discovery_server.env.

  SUPER_CLIENT, not CLIENT: a client learns only of endpoints that match its own, but the
  recorder (record --all) and the svr topic tools must see every topic of the domain.
  Transports as in two_hosts.xml (UDPv4, 8 MiB socket buffers; see the sysctl drop-in).
  The DDS domain id plays no part in discovery-server discovery: one server, one system.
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
            <discoveryProtocol>SUPER_CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4>
                      <address>192.168.1.10</address>
                      <port>11811</port>
                    </udpv4>
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
