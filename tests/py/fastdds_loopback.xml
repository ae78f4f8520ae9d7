<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS profile of the rclpy test peers that list every node parameter: UDPv4 on the
     loopback interface only (no shared memory, no other interface). The peer then advertises
     only 127.0.0.1 locators, and RustDDS sizes its datagrams for them by the loopback MTU
     (64 kB) instead of the host interface's (e.g. 1400 - 48 bytes), so the 2.1 kB unfiltered
     list_parameters reply is sent as one DATA submessage. RustDDS 0.15.1 sends larger service
     replies as DATA_FRAG, which the rclpy (Fast DDS 2.14) client never accepts; see
     tests/node_params.rs. -->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="loopback_only" is_default_profile="true">
      <rtps>
        <userTransports><transport_id>udp_loopback</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
