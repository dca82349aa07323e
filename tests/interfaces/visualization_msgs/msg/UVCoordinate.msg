# A texture coordinate of a marker's vertex.
float32 u
float32 v
