# contour_grouping node: its own ROS parameters with their defaults, in the standard
# params-file format (`contour_grouping node --ros-args --params-file config/node.yaml`).
# The engine's parameters (config/default.yaml) can be given here too, nested the same way
# (e.g. `filter: {particles: 50}`), or as flat ROS names (`filter.particles`) with `-p`.
/**:
  ros__parameters:
    image_topic: image                # sensor_msgs/Image input (a relative name: under the namespace)
    compressed_topic: image/compressed  # sensor_msgs/CompressedImage input (png or jpeg)
    use_compressed: false             # also subscribe to compressed_topic
    input_is_edge_map: false          # the images are edge-strength maps (mono8), not photographs: no Canny
    models: [bottle]                  # built-in silhouettes (bottle, mug, swan, apple) or model files
    enable_debug_image: false         # publish ~/debug_image (rgb8, grouped segments drawn)
    publish_particles: true           # publish ~/particles (geometry_msgs/PoseArray)
    publish_path: true                # publish ~/path (nav_msgs/Path of the best walk)
    marker_scale: 0.001               # metres per image pixel of markers, particles and path
    marker_line_width_px: 2.0         # marker line width (pixels)
    marker_text_height_px: 14.0       # label text height (pixels)
    max_rate_hz: 0.0                  # process at most this many frames per second (0 = no limit)
    image_reliability: best_effort    # image subscription QoS: best_effort (keep last 1) or reliable
    output_depth: 5                   # history depth of the reliable outputs
    max_image_pixels: 16777216        # larger images are refused before decoding
    stats_period_s: 5.0               # seconds between counter reports in the log
