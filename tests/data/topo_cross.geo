// A 1 m square with two joints crossing in an X at (0.5, 0.5), both with tips inside the rock
// (from (0.2, 0.2) to (0.8, 0.8) and from (0.8, 0.2) to (0.2, 0.8)), embedded in the surface.
// For the topology tests.
If (!Exists(size)) size = 0.1; EndIf
Point(1) = {0, 0, 0, size};
Point(2) = {1, 0, 0, size};
Point(3) = {1, 1, 0, size};
Point(4) = {0, 1, 0, size};
Point(5) = {0.2, 0.2, 0, size};
Point(6) = {0.8, 0.8, 0, size};
Point(7) = {0.8, 0.2, 0, size};
Point(8) = {0.2, 0.8, 0, size};
Point(9) = {0.5, 0.5, 0, size};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Line(5) = {5, 9};
Line(6) = {9, 6};
Line(7) = {7, 9};
Line(8) = {9, 8};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Curve{5, 6, 7, 8} In Surface{1};
Mesh.Algorithm = 6;
Physical Surface("rock") = {1};
Physical Curve("joint1") = {5, 6};
Physical Curve("joint2") = {7, 8};
Physical Curve("bottom") = {1};
Physical Curve("right") = {2};
Physical Curve("top") = {3};
Physical Curve("left") = {4};
