// A 2 m square about the origin with a 16-sided polygonal borehole of circumradius 0.1 at the
// centre (Physical Curve "hole"), a square block [0.3, 0.5] x [-0.1, 0.1] meshed as its own
// surface and outlined by the curve "outline", and a radial "crack" along y = 0 from the hole's
// vertex (0.1, 0) to the middle (0.3, 0) of the block's left side. For the chamber test of a
// block surrounded by gas (all joints broken).
If (!Exists(size)) size = 0.1; EndIf
hs = 0.3 * size; // near the hole and the block
Point(1) = {-1, -1, 0, size};
Point(2) = {1, -1, 0, size};
Point(3) = {1, 1, 0, size};
Point(4) = {-1, 1, 0, size};
For k In {0:15}
  Point(10 + k) = {0.1 * Cos(k * 2 * Pi / 16), 0.1 * Sin(k * 2 * Pi / 16), 0, hs};
EndFor
Point(30) = {0.3, -0.1, 0, hs};
Point(31) = {0.5, -0.1, 0, hs};
Point(32) = {0.5, 0.1, 0, hs};
Point(33) = {0.3, 0.1, 0, hs};
Point(34) = {0.3, 0, 0, hs};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
For k In {0:14}
  Line(10 + k) = {10 + k, 11 + k};
EndFor
Line(25) = {25, 10};
Line(30) = {30, 31};
Line(31) = {31, 32};
Line(32) = {32, 33};
Line(33) = {33, 34};
Line(34) = {34, 30};
Line(35) = {10, 34};
Curve Loop(1) = {1, 2, 3, 4};
Curve Loop(2) = {10:25};
Curve Loop(3) = {30:34};
Plane Surface(1) = {1, 2, 3};
Plane Surface(2) = {3};
Curve{35} In Surface{1};
Mesh.Algorithm = 6;
Physical Surface("rock") = {1, 2};
Physical Curve("hole") = {10:25};
Physical Curve("outline") = {30:34};
Physical Curve("crack") = {35};
Physical Curve("outer") = {1:4};
