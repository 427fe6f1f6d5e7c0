<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>cns_controller</name>
  <version>0.1.0</version>
  <description>CNS gain programming (K 4.11-4.15), on-line velocity-gain schedule, delayed-reflex amplification, reference generation.</description>
  <maintainer email="maintainers@neuromuscular-loop.org">Neuromuscular loop maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>neuromuscular_common</exec_depend>
  <exec_depend>arm_dynamics</exec_depend>
  <exec_depend>muscle_model</exec_depend>
  <exec_depend>spindle_reflex</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
