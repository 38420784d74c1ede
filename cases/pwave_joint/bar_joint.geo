// The seed's section 4.1 bar (L x W) with a joint across it at x = X_joint: two structured
// halves that share the joint line, so fdemcl splits its nodes and inserts joint elements.
If (!Exists(L)) L = 300.0; EndIf
If (!Exists(W)) W = 1.0; EndIf
If (!Exists(X_joint)) X_joint = 150.0; EndIf
If (!Exists(size)) size = 0.5; EndIf

Point(1) = {0, 0, 0};
Point(2) = {X_joint, 0, 0};
Point(3) = {L, 0, 0};
Point(4) = {L, W, 0};
Point(5) = {X_joint, W, 0};
Point(6) = {0, W, 0};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 5};
Line(5) = {5, 6};
Line(6) = {6, 1};
Line(7) = {2, 5}; // the joint
Curve Loop(1) = {1, 7, 5, 6};
Plane Surface(1) = {1};
Curve Loop(2) = {2, 3, 4, -7};
Plane Surface(2) = {2};

n1 = Round(X_joint / size) + 1;
n2 = Round((L - X_joint) / size) + 1;
ny = Round(W / size) + 1;
If (ny < 2) ny = 2; EndIf
Transfinite Curve{1, 5} = n1;
Transfinite Curve{2, 4} = n2;
Transfinite Curve{3, 6, 7} = ny;
Transfinite Surface{1} = {1, 2, 5, 6} Alternate;
Transfinite Surface{2} = {2, 3, 4, 5} Alternate;

Physical Surface("rock") = {1, 2};
Physical Curve("bottom") = {1, 2};
Physical Curve("right") = {3};
Physical Curve("top") = {4, 5};
Physical Curve("left") = {6};
Physical Curve("joint") = {7};
