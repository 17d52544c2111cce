<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>formation_control</name>
  <version>0.1.0</version>
  <description>Multi-robot formation control of car-like robots with bounded goal and collision-avoidance potential functions: one agent node per robot, a supervisor, a launcher and an in-process simulator.</description>
  <maintainer email="formation-control@example.com">formation_control developers</maintainer>
  <license>Apache-2.0</license>

  <!-- what formation_control/ and launch/ import (test/test_packaging.py checks it) -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <!-- the bag recorder; pip keys: rosdep/formation_control.yaml -->
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-mcap-pip</exec_depend>
  <!-- formation-world's bullet engine (engine: bullet); a pip key: rosdep/formation_control.yaml -->
  <exec_depend>python3-pybullet-pip</exec_depend>

  <!-- what test/ imports besides -->
  <test_depend>builtin_interfaces</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-mcap-ros2-support-pip</test_depend>
  <!-- the independent reference of core/reeds_shepp.py -->
  <test_depend>python3-ompl-pip</test_depend>
  <!-- the independent reference of core/footprint.py -->
  <test_depend>python3-shapely</test_depend>
  <!-- the pep257 test's fallback where ament_pep257 is absent -->
  <test_depend>python3-pydocstyle</test_depend>
  <test_depend>ament_copyright</test_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
