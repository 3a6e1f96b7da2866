<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile for every ROS process the tests and benchmarks start: user and discovery
  traffic stay on 127.0.0.1 (UDPv4) and shared memory, nothing reaches another interface.
  Pair it with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, which makes rmw_fastrtps drop the
  multicast discovery locators and use 127.0.0.1 as the only initial peer.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>ratmotion_udp_loopback</transport_id>
      <type>UDPv4</type>
      <interfaceWhiteList>
        <address>127.0.0.1</address>
      </interfaceWhiteList>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>ratmotion_shm</transport_id>
      <type>SHM</type>
      <segment_size>33554432</segment_size>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="ratmotion_loopback_participant" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>ratmotion_udp_loopback</transport_id>
        <transport_id>ratmotion_shm</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
