# One object found in an image: its grouped contour and the skeleton walk that grouped it.

# Name of the shape model that was walked.
string model
# Detection score; comparable across images.
float64 score
# Bounding box of the grouped contour, [x0, y0, x1, y1] in image pixels.
float64[4] bbox
# Grouped segments in contour order.
ContourSegment[] segments
# The best particle's walk along the model skeleton, first point first.
SkeletonPoint[] skeleton
