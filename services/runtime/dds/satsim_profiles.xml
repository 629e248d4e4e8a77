<?xml version="1.0" encoding="UTF-8" ?>
<!--
  satsim DDS profiles: the only participant configurations the project uses (services/runtime).
  Every participant keeps all traffic on this machine:
    - builtin transports off; user transports: shared memory, and UDPv4 whitelisted to 127.0.0.1;
    - metatraffic (discovery) unicast on 127.0.0.1 only: no multicast locator at all;
    - user data between processes of this host through shared memory (no defaultUnicastLocatorList, below);
    - discovery by initial peers on 127.0.0.1 (satsim_peers) or by a Fast DDS discovery server on
      127.0.0.1 (satsim_client; the server runs with satsim_discovery_server).
  The runtime sets the domain id, the participant name and (for satsim_client) the server address
  from the scenario; nothing else is changed in code.
-->
<dds>
  <profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>satsim_shm</transport_id>
        <type>SHM</type>
        <segment_size>4194304</segment_size>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>satsim_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <!-- An initial peer without a port is tried for participant ids 0..range-1. -->
        <maxInitialPeersRange>64</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="satsim_peers">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>satsim_shm</transport_id>
          <transport_id>satsim_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SIMPLE</discoveryProtocol>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        <!-- No defaultUnicastLocatorList: a list given here replaces the transports' own user-data locators, and
             one naming only 127.0.0.1 left the shared-memory transport without a locator, so every sample went
             through UDP loopback (until session 21). Without it the user data go through shared memory (Fast DDS
             2.9 then announces no UDP user-data locator; the Cyclone DDS drivers of Interop.* still reach us) and
             nothing names another address than 127.0.0.1 (DdsProfile.AParticipantAnnouncesOnly...). -->
      </rtps>
    </participant>

    <participant profile_name="satsim_client">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>satsim_shm</transport_id>
          <transport_id>satsim_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>127.0.0.1</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
        <!-- No defaultUnicastLocatorList, as in satsim_peers. -->
      </rtps>
    </participant>

    <participant profile_name="satsim_discovery_server">
      <rtps>
        <prefix>44.53.00.5f.45.50.52.4f.53.49.4d.41</prefix>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>satsim_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SERVER</discoveryProtocol>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address><port>11811</port></udpv4></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
