# A Pose with reference coordinate frame and timestamp

std_msgs/Header header
Pose pose
