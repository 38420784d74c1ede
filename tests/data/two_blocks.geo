// Two 1 m x 1 m blocks, 0.1 m apart along x: separate bodies for the contact tests.
If (!Exists(size)) size = 0.25; EndIf
If (!Exists(gap)) gap = 0.01; EndIf
Point(1) = {0, 0, 0, size};
Point(2) = {1, 0, 0, size};
Point(3) = {1, 1, 0, size};
Point(4) = {0, 1, 0, size};
Point(5) = {1 + gap, 0, 0, size};
Point(6) = {2 + gap, 0, 0, size};
Point(7) = {2 + gap, 1, 0, size};
Point(8) = {1 + gap, 1, 0, size};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Line(5) = {5, 6}; Line(6) = {6, 7}; Line(7) = {7, 8}; Line(8) = {8, 5};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Curve Loop(2) = {5, 6, 7, 8};
Plane Surface(2) = {2};
Physical Surface("left_block") = {1};
Physical Surface("right_block") = {2};
