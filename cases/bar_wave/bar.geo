// The seed's section 4.1 bar: L x W, structured triangles of size `size` (set by fdemcl from
// [mesh] size; L and W may be set through [mesh] parameters).
If (!Exists(L)) L = 300.0; EndIf
If (!Exists(W)) W = 1.0; EndIf
If (!Exists(size)) size = 0.5; EndIf

Point(1) = {0, 0, 0};
Point(2) = {L, 0, 0};
Point(3) = {L, W, 0};
Point(4) = {0, W, 0};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};

nx = Round(L / size) + 1;
ny = Round(W / size) + 1;
If (ny < 2) ny = 2; EndIf
Transfinite Curve{1, 3} = nx;
Transfinite Curve{2, 4} = ny;
Transfinite Surface{1} = {1, 2, 3, 4} Alternate;

Physical Surface("rock") = {1};
Physical Curve("bottom") = {1};
Physical Curve("right") = {2};
Physical Curve("top") = {3};
Physical Curve("left") = {4};
