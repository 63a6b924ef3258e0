// A rectangular end sill, 0.10 m long and 0.05 m high, for a stilling basin
// ([bed] shape = "profile" in a scene; reference.geometry_import reads it with gmsh).
// Coordinates in metres: x along the channel (downstream), y up, the drawing in gmsh's plane
// z = 0; x = 0 is the sill's upstream face, the channel floor is y = 0 (the upstream bed).
// Drawn as a closed shape: the bed is the upper envelope of the curves (the top and the two
// vertical faces), with the flat floor y = 0 outside the drawing. Place it in the channel with
// [bed] offset (channel x = x + offset).
length = 0.10;
height = 0.05;
Point(1) = {0, 0, 0};
Point(2) = {length, 0, 0};
Point(3) = {length, height, 0};
Point(4) = {0, height, 0};
Line(1) = {1, 2};          // sill bottom, on the floor (hidden under the top)
Line(2) = {2, 3};          // downstream face
Line(3) = {3, 4};          // top (crest)
Line(4) = {4, 1};          // upstream face
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
