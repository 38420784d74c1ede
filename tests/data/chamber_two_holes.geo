// A 2 m square about the origin with two 16-sided polygonal boreholes of circumradius 0.1 at
// (-0.3, 0) ("hole1") and (0.3, 0) ("hole2"), joined along y = 0 by the curve "bridge" from
// hole1's vertex (-0.2, 0) to hole2's vertex (0.2, 0). For the chamber test of merged chambers.
If (!Exists(size)) size = 0.1; EndIf
hs = 0.3 * size; // near the holes
Point(1) = {-1, -1, 0, size};
Point(2) = {1, -1, 0, size};
Point(3) = {1, 1, 0, size};
Point(4) = {-1, 1, 0, size};
For k In {0:15}
  Point(10 + k) = {-0.3 + 0.1 * Cos(k * 2 * Pi / 16), 0.1 * Sin(k * 2 * Pi / 16), 0, hs};
  Point(30 + k) = {0.3 - 0.1 * Cos(k * 2 * Pi / 16), -0.1 * Sin(k * 2 * Pi / 16), 0, hs};
EndFor
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
For k In {0:14}
  Line(10 + k) = {10 + k, 11 + k};
  Line(30 + k) = {30 + k, 31 + k};
EndFor
Line(25) = {25, 10};
Line(45) = {45, 30};
Line(50) = {10, 30};
Curve Loop(1) = {1, 2, 3, 4};
Curve Loop(2) = {10:25};
Curve Loop(3) = {30:45};
Plane Surface(1) = {1, 2, 3};
Curve{50} In Surface{1};
Mesh.Algorithm = 6;
Physical Surface("rock") = {1};
Physical Curve("hole1") = {10:25};
Physical Curve("hole2") = {30:45};
Physical Curve("bridge") = {50};
Physical Curve("outer") = {1:4};
