// Two boreholes for tests/test_blast.cpp: a W x H rock mass (3 m x 3 m by default) with holes of
// radius R0 at (-0.5, 0) ("hole0") and (0.5, 0) ("hole1"), the free face `burden` above them, and
// the straight curve "bridge" along y = 0 from hole0's wall point (-0.5 + R0, 0) to hole1's
// (0.5 - R0, 0), embedded in the rock so that a chain of mesh edges (joints in a fracture region)
// joins the two walls. Each wall is an 8-gon (2 edges per quarter arc); the mesh is graded from
// size_hole at the walls to `size` at distance `grade`.
If (!Exists(size)) size = 0.3; EndIf
If (!Exists(size_hole)) size_hole = 0.08; EndIf
If (!Exists(R0)) R0 = 0.05; EndIf
If (!Exists(burden)) burden = 1.0; EndIf
If (!Exists(W)) W = 3.0; EndIf
If (!Exists(H)) H = 3.0; EndIf
If (!Exists(grade)) grade = 1.5; EndIf
Point(1) = {-W / 2, burden - H, 0, size};
Point(2) = {W / 2, burden - H, 0, size};
Point(3) = {W / 2, burden, 0, size};
Point(4) = {-W / 2, burden, 0, size};
Line(1) = {1, 2}; // bottom
Line(2) = {2, 3}; // right
Line(3) = {3, 4}; // top
Line(4) = {4, 1}; // left
// hole h at (cx, 0): centre point 10 h + 10, wall points at 0, 90, 180 and 270 degrees
For h In {0:1}
  cx = -0.5 + h;
  c = 10 * h + 10;
  Point(c) = {cx, 0, 0, size_hole};
  Point(c + 1) = {cx + R0, 0, 0, size_hole};
  Point(c + 2) = {cx, R0, 0, size_hole};
  Point(c + 3) = {cx - R0, 0, 0, size_hole};
  Point(c + 4) = {cx, -R0, 0, size_hole};
  Circle(c + 1) = {c + 1, c, c + 2};
  Circle(c + 2) = {c + 2, c, c + 3};
  Circle(c + 3) = {c + 3, c, c + 4};
  Circle(c + 4) = {c + 4, c, c + 1};
  Transfinite Curve{c + 1 : c + 4} = 3;
  Curve Loop(h + 2) = {c + 1 : c + 4};
EndFor
Line(30) = {11, 23}; // the bridge: hole0's (-0.45, 0) to hole1's (0.45, 0)
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1, 2, 3};
Curve{30} In Surface{1};
Physical Surface("rock") = {1};
Physical Curve("bottom") = {1};
Physical Curve("right") = {2};
Physical Curve("top") = {3};
Physical Curve("left") = {4};
Physical Curve("hole0") = {11:14};
Physical Curve("hole1") = {21:24};
Physical Curve("bridge") = {30};
Field[1] = Distance;
Field[1].CurvesList = {11:14, 21:24};
Field[1].NumPointsPerCurve = 50;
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
