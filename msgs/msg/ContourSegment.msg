# A line segment of a grouped contour, in image pixels (x right, y down).
# Endpoints are ordered along the contour: a comes before b.

float64[2] a
float64[2] b
# Number of edge pixels the segment was fitted to.
uint32 support
# Mean edge strength of those pixels, 0..1.
float64 strength
