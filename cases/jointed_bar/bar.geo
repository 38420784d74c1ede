// A bar L x W of one rock: the three joints of the scene's [[joint_set]] are embedded into it
// by fdemcl (issue 13), which splits the top and bottom lines where they end, so the mesh is
// unstructured (gmsh's Frontal-Delaunay) at about `size`.
If (!Exists(L)) L = 400.0; EndIf
If (!Exists(W)) W = 1.0; EndIf
If (!Exists(size)) size = 1.0; EndIf
Point(1) = {0, 0, 0, size};
Point(2) = {L, 0, 0, size};
Point(3) = {L, W, 0, size};
Point(4) = {0, W, 0, size};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Physical Surface("rock") = {1};
Physical Curve("bottom") = {1};
Physical Curve("right") = {2};
Physical Curve("top") = {3};
Physical Curve("left") = {4};
