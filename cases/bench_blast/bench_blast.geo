// Issue 15: a bench blast in section. The floor is y = 0, the toe at x = 0, the bench top at
// y = H; the face rises from the toe at face_angle degrees from the horizontal and leans back
// into the rock (crest at x = -H / tan(face_angle)); the upper bench reaches back to x = -back,
// the floor runs forward to x = front (where the muck lands) and rock lies below the floor down
// to y = -depth. Five holes of radius R0 at the height hole_y: the first `burden` behind the face
// (measured horizontally at that height), the others `spacing` apart behind it (the section
// cuts the row along its line: see README.md). Curves "left" (back), "right" (the floor's end)
// and "bottom" are cut boundaries; "top", "face" and "floor" free surfaces; "hole0" ... "hole4"
// the walls, hole0 nearest the face.
//
// Mesh grading (all sizes scale with `size`, so --set mesh.size=S alone refines the whole case):
// `size` far away; size_zone = zone_ratio * size in the fractured zone (a box from zone_behind
// behind the last hole to zone_front in front of the toe, from zone_depth below the floor to the
// top), growing to `size` over zone_grade; size_hole = hole_ratio * size_zone at the walls,
// growing to size_zone over hole_grade.
If (!Exists(size)) size = 0.28; EndIf
If (!Exists(zone_ratio)) zone_ratio = 0.25; EndIf
If (!Exists(hole_ratio)) hole_ratio = 0.6; EndIf
If (!Exists(H)) H = 12.0; EndIf
If (!Exists(face_angle)) face_angle = 75.0; EndIf
If (!Exists(back)) back = 30.0; EndIf
If (!Exists(front)) front = 10.0; EndIf
If (!Exists(depth)) depth = 6.0; EndIf
If (!Exists(R0)) R0 = 0.05; EndIf
If (!Exists(hole_y)) hole_y = 4.0; EndIf
If (!Exists(burden)) burden = 3.5; EndIf
If (!Exists(spacing)) spacing = 4.0; EndIf
If (!Exists(zone_behind)) zone_behind = 3.0; EndIf
If (!Exists(zone_front)) zone_front = 3.0; EndIf
If (!Exists(zone_depth)) zone_depth = 1.5; EndIf
If (!Exists(zone_grade)) zone_grade = 3.0; EndIf
If (!Exists(hole_grade)) hole_grade = 1.0; EndIf
size_zone = zone_ratio * size;
size_hole = hole_ratio * size_zone;
cot = Cos(face_angle * Pi / 180) / Sin(face_angle * Pi / 180);
x_crest = -H * cot;
x_face_hole = -hole_y * cot; // the face at the holes' height

Point(1) = {-back, -depth, 0, size};
Point(2) = {front, -depth, 0, size};
Point(3) = {front, 0, 0, size};
Point(4) = {0, 0, 0, size};
Point(5) = {x_crest, H, 0, size};
Point(6) = {-back, H, 0, size};
Line(1) = {1, 2}; // bottom
Line(2) = {2, 3}; // right: the floor's end
Line(3) = {3, 4}; // floor in front of the toe
Line(4) = {4, 5}; // face
Line(5) = {5, 6}; // bench top
Line(6) = {6, 1}; // left: the rock behind
Curve Loop(1) = {1:6};

// hole h at (x_face_hole - burden - h spacing, hole_y): centre 10 h + 10, four quarter arcs
For h In {0:4}
  cx = x_face_hole - burden - h * spacing;
  c = 10 * h + 10;
  Point(c) = {cx, hole_y, 0, size_hole};
  Point(c + 1) = {cx + R0, hole_y, 0, size_hole};
  Point(c + 2) = {cx, hole_y + R0, 0, size_hole};
  Point(c + 3) = {cx - R0, hole_y, 0, size_hole};
  Point(c + 4) = {cx, hole_y - R0, 0, size_hole};
  Circle(c + 1) = {c + 1, c, c + 2};
  Circle(c + 2) = {c + 2, c, c + 3};
  Circle(c + 3) = {c + 3, c, c + 4};
  Circle(c + 4) = {c + 4, c, c + 1};
  Curve Loop(h + 2) = {c + 1 : c + 4};
EndFor
Plane Surface(1) = {1 : 6};

Physical Surface("rock") = {1};
Physical Curve("bottom") = {1};
Physical Curve("right") = {2};
Physical Curve("floor") = {3};
Physical Curve("face") = {4};
Physical Curve("top") = {5};
Physical Curve("left") = {6};
Physical Curve("hole0") = {11:14};
Physical Curve("hole1") = {21:24};
Physical Curve("hole2") = {31:34};
Physical Curve("hole3") = {41:44};
Physical Curve("hole4") = {51:54};

Field[1] = Distance;
Field[1].CurvesList = {11:14, 21:24, 31:34, 41:44, 51:54};
Field[1].NumPointsPerCurve = 40;
Field[2] = Threshold;
Field[2].InField = 1;
Field[2].SizeMin = size_hole;
Field[2].SizeMax = size;
Field[2].DistMin = 0.0;
Field[2].DistMax = hole_grade * (size - size_hole) / (size_zone - size_hole);
Field[3] = Box;
Field[3].VIn = size_zone;
Field[3].VOut = size;
Field[3].XMin = x_face_hole - burden - 4 * spacing - zone_behind;
Field[3].XMax = zone_front;
Field[3].YMin = -zone_depth;
Field[3].YMax = H + 1;
Field[3].Thickness = zone_grade;
Field[4] = Min;
Field[4].FieldsList = {2, 3};
Background Field = 4;
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromPoints = 0;
Mesh.MeshSizeFromCurvature = 0;
