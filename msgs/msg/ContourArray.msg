# All detections of one image.

# Stamp and frame_id copied from the image the detections were found in.
std_msgs/Header header
# Size of that image, pixels.
uint32 width
uint32 height
# Time the pipeline took on this image, milliseconds.
float64 processing_ms
# Detections, best score first.
ContourDetection[] detections
