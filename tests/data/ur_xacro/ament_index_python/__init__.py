"""Stand-in for ROS's ament_index_python, which is not on the Python registry: just what ROS's
xacro asks of it, `$(find PKG)` resolved as PKG's share folder under AMENT_PREFIX_PATH."""
