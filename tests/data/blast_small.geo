// A small blast block for tests/test_blast.cpp: a W x H rock mass (3 m x 3 m by default) with a
// borehole of radius R0 at (0, 0) and the free face `burden` above it, the mesh graded from
// size_hole at the wall to `size` at distance `grade` (as cases/throw_blast/throw_blast.geo).
If (!Exists(size)) size = 0.3; EndIf
If (!Exists(size_hole)) size_hole = 0.08; EndIf
If (!Exists(R0)) R0 = 0.05; EndIf
If (!Exists(burden)) burden = 1.0; EndIf
If (!Exists(W)) W = 3.0; EndIf
If (!Exists(H)) H = 3.0; EndIf
If (!Exists(grade)) grade = 1.5; EndIf
SetFactory("OpenCASCADE");
Rectangle(1) = {-W / 2, burden - H, 0, W, H};
Disk(2) = {0, 0, 0, R0};
BooleanDifference(3) = { Surface{1}; Delete; }{ Surface{2}; Delete; };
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
Field[1] = Distance;
Field[1].CurvesList = {hole()};
Field[1].NumPointsPerCurve = 200;
Field[2] = Threshold;
Field[2].InField = 1;
Field[2].SizeMin = size_hole;
Field[2].SizeMax = size;
Field[2].DistMin = 0.0;
Field[2].DistMax = grade;
Background Field = 2;
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromPoints = 0;
Mesh.MeshSizeFromCurvature = 0;
