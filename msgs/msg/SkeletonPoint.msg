# A center point of the skeleton walk: position and radius of its maximal disk, in image pixels.

float64 x
float64 y
float64 r
