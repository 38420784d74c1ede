// A 1 m square with an edge crack: a joint from the left side (0, 0.5) to a tip inside the
// rock at (0.6, 0.5), embedded in the surface. For the topology tests.
If (!Exists(size)) size = 0.1; EndIf
Point(1) = {0, 0, 0, size};
Point(2) = {1, 0, 0, size};
Point(3) = {1, 1, 0, size};
Point(4) = {0, 1, 0, size};
Point(5) = {0, 0.5, 0, size};
Point(6) = {0.6, 0.5, 0, size};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 5};
Line(5) = {5, 1};
Line(6) = {5, 6};
Curve Loop(1) = {1, 2, 3, 4, 5};
Plane Surface(1) = {1};
Curve{6} In Surface{1};
Mesh.Algorithm = 6;
Physical Surface("rock") = {1};
Physical Curve("crack") = {6};
Physical Curve("bottom") = {1};
Physical Curve("right") = {2};
Physical Curve("top") = {3};
Physical Curve("left") = {4, 5};
