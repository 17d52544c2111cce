<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS profile for many processes on one machine (math S7): shared memory only, no UDP
     socket at all. Use with ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT and
     FASTRTPS_DEFAULT_PROFILES_FILE pointing here (formation-launch --shm does both). -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>shm_only</transport_id>
      <type>SHM</type>
      <segment_size>4194304</segment_size>
      <port_queue_capacity>4096</port_queue_capacity>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="shm_only_participant" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>shm_only</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
