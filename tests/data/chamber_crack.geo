// A 2 m square about the origin with a 16-sided polygonal borehole of circumradius 0.1 at the
// centre (Physical Curve "hole"), and a straight radial line along y = 0 from the hole's vertex
// (0.1, 0) to the right side: "crack" from the wall to (0.5, 0), then "ligament" to (1, 0), both
// embedded so that the mesh has edges along them. For the chamber tests: "crack" as a joint
// curve, or the whole line broken in a fracture region.
If (!Exists(size)) size = 0.1; EndIf
hs = 0.5 * size; // near the hole: at size 0.1 its 16 sides stay single edges
Point(1) = {-1, -1, 0, size};
Point(2) = {1, -1, 0, size};
Point(3) = {1, 0, 0, size};
Point(4) = {1, 1, 0, size};
Point(5) = {-1, 1, 0, size};
For k In {0:15}
  Point(10 + k) = {0.1 * Cos(k * 2 * Pi / 16), 0.1 * Sin(k * 2 * Pi / 16), 0, hs};
EndFor
Point(30) = {0.5, 0, 0, 0.5 * size};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 5};
Line(5) = {5, 1};
For k In {0:14}
  Line(10 + k) = {10 + k, 11 + k};
EndFor
Line(25) = {25, 10};
Line(30) = {10, 30};
Line(31) = {30, 3};
Curve Loop(1) = {1, 2, 3, 4, 5};
Curve Loop(2) = {10:25};
Plane Surface(1) = {1, 2};
Curve{30, 31} In Surface{1};
Mesh.Algorithm = 6;
Physical Surface("rock") = {1};
Physical Curve("hole") = {10:25};
Physical Curve("crack") = {30};
Physical Curve("ligament") = {31};
Physical Curve("outer") = {1:5};
