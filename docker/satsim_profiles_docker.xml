<?xml version="1.0" encoding="UTF-8" ?>
<!--
  satsim DDS profiles inside containers (docker/compose.yaml, `satsim run --docker`; docs/docker.md).
  The same profile names as services/runtime/dds/satsim_profiles.xml, for the project's own compose
  network instead of loopback:
    - builtin transports off; one user transport: UDPv4 on the container's interfaces, which are its
      loopback and the project's internal bridge network (no route off the host);
    - no shared memory between containers (each has its own ipc namespace); data-sharing is off too
      (the image sets SATSIM_DDS_DATA_SHARING=off, read by the runtime);
    - discovery only through the Fast DDS discovery server of the compose project (CLIENT): no
      multicast, no initial peers. The runtime sets the server address from SATSIM_DISCOVERY_SERVER
      (host:port; the host name is resolved), so both profiles are clients here.
  The discovery server itself runs as `fast-discovery-server -i 0 -p 11811` in its container.
-->
<dds>
  <profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>satsim_udp_compose</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="satsim_client">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>satsim_udp_compose</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <participant profile_name="satsim_peers">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>satsim_udp_compose</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
