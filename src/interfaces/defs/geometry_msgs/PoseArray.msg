# An array of poses with a header for global reference.

std_msgs/Header header

Pose[] poses
