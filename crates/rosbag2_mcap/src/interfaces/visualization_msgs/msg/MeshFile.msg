# A mesh file's name (with its extension) and bytes.
string filename
uint8[] data
