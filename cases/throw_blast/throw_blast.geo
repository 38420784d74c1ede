// The seed's section 4.2: a 16 m x 7 m rock mass, a borehole of radius R0 at (0, 0) with the
// free face 2 m above it (minimum burden), a mesh graded from the hole (size_hole at the wall
// to size far away). Every interior edge becomes a joint (the scene's fracture region).
If (!Exists(size)) size = 0.35; EndIf
If (!Exists(size_hole)) size_hole = 0.035; EndIf
If (!Exists(R0)) R0 = 0.05; EndIf
If (!Exists(burden)) burden = 2.0; EndIf
W = 16.0; H = 7.0;
SetFactory("OpenCASCADE");
Rectangle(1) = {-W / 2, burden - H, 0, W, H};
Disk(2) = {0, 0, 0, R0};
BooleanDifference(3) = { Surface{1}; Delete; }{ Surface{2}; Delete; };
// curves of the holed rectangle, found by position
eps = 1e-6;
bottom() = Curve In BoundingBox{-W / 2 - eps, burden - H - eps, -1, W / 2 + eps, burden - H + eps, 1};
top() = Curve In BoundingBox{-W / 2 - eps, burden - eps, -1, W / 2 + eps, burden + eps, 1};
left() = Curve In BoundingBox{-W / 2 - eps, burden - H - eps, -1, -W / 2 + eps, burden + eps, 1};
right() = Curve In BoundingBox{W / 2 - eps, burden - H - eps, -1, W / 2 + eps, burden + eps, 1};
hole() = Curve In BoundingBox{-R0 - eps, -R0 - eps, -1, R0 + eps, R0 + eps, 1};
Physical Surface("rock") = {3};
Physical Curve("top") = {top()};
Physical Curve("bottom") = {bottom()};
Physical Curve("left") = {left()};
Physical Curve("right") = {right()};
Physical Curve("hole") = {hole()};
// grading: size_hole at the wall, growing linearly to `size` 5 m away
Field[1] = Distance;
Field[1].CurvesList = {hole()};
Field[1].NumPointsPerCurve = 200;
Field[2] = Threshold;
Field[2].InField = 1;
Field[2].SizeMin = size_hole;
Field[2].SizeMax = size;
Field[2].DistMin = 0.0;
Field[2].DistMax = 5.0;
Background Field = 2;
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromPoints = 0;
Mesh.MeshSizeFromCurvature = 0;
