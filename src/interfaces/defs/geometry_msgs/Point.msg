# This contains the position of a point in free space
float64 x
float64 y
float64 z
