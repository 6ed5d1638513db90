<?xml version="1.0" encoding="UTF-8" ?>
<!-- Cyclone DDS 0.10 configuration of a ground station that joins an Apiary swarm running with
     --network loopback (the default): only 127.0.0.1, no multicast, unicast discovery of the
     participants on this host (Apiary's processes announce themselves to 127.0.0.1 for
     participant indices 0-63, and Cyclone to indices 0-60). Use it with
     CYCLONEDDS_URI=file://$PWD/tests/interop/cyclone/cyclonedds-loopback.xml
     (docs/ground-station.md). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
    </Discovery>
  </Domain>
</CycloneDDS>
