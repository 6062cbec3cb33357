<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS 0.10.2 configuration for a single host without multicast: everything on loopback.
  Use:  export CYCLONEDDS_URI=file:///path/to/deploy/cyclonedds-loopback.xml
  Domain Id="any": the domain id passed to dds_create_participant (e.g. auv::dds::DomainParticipant(42))
  selects the domain, so one file serves every domain (tests give each test its own).
-->
<CycloneDDS xmlns="https://cdds.io/config"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain Id="any">
    <General>
      <Interfaces>
        <!-- Selecting lo turns multicast off; Cyclone then adds 127.0.0.1 as a unicast discovery peer itself. -->
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <!-- Unicast discovery probes fixed per-index ports: allow more than the default 10 participants per domain. -->
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
      <!-- A dead participant (and with it every writer) is dropped after ~1 s instead of the default 10 s. -->
      <LeaseDuration>1s</LeaseDuration>
    </Discovery>
    <Tracing>
      <Verbosity>warning</Verbosity>
      <OutputFile>stderr</OutputFile>
    </Tracing>
  </Domain>
</CycloneDDS>
