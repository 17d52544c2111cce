# rosdep keys for the Python packages formation_control takes from PyPI that rosdistro
# does not map. Register once on a machine that builds with colcon:
#   echo "yaml file://$PWD/rosdep/formation_control.yaml" | \
#       sudo tee /etc/ros/rosdep/sources.list.d/50-formation-control.list && rosdep update
python3-rosbags-pip:
  debian:
    pip:
      packages: [rosbags]
  ubuntu:
    pip:
      packages: [rosbags]
python3-mcap-pip:
  debian:
    pip:
      packages: [mcap]
  ubuntu:
    pip:
      packages: [mcap]
python3-mcap-ros2-support-pip:
  debian:
    pip:
      packages: [mcap-ros2-support]
  ubuntu:
    pip:
      packages: [mcap-ros2-support]
python3-ompl-pip:
  debian:
    pip:
      packages: [ompl]
  ubuntu:
    pip:
      packages: [ompl]
python3-pybullet-pip:
  debian:
    pip:
      packages: [pybullet]
  ubuntu:
    pip:
      packages: [pybullet]
