// A block of side a resting on a fixed 30-degree incline (region "slope"), a gap g above it.
If (!Exists(size)) size = 0.25; EndIf
If (!Exists(a)) a = 0.5; EndIf
If (!Exists(g)) g = 1e-4; EndIf
L = 4.0;
th = 30 * Pi / 180;
H = L * Tan(th);
// the incline: a right-angled wedge, slope from (0, H) down to (L, 0)
Point(1) = {0, 0, 0, size};
Point(2) = {L, 0, 0, size};
Point(3) = {0, H, 0, size};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 1};
Curve Loop(1) = {1, 2, 3};
Plane Surface(1) = {1};
// the block, its base on the slope 1 m from the top
dx = Cos(th); dy = -Sin(th); nx = Sin(th); ny = Cos(th);
x0 = 1.0 * dx + g * nx; y0 = H + 1.0 * dy + g * ny;
Point(4) = {x0, y0, 0, size};
Point(5) = {x0 + a * dx, y0 + a * dy, 0, size};
Point(6) = {x0 + a * dx + a * nx, y0 + a * dy + a * ny, 0, size};
Point(7) = {x0 + a * nx, y0 + a * ny, 0, size};
Line(4) = {4, 5};
Line(5) = {5, 6};
Line(6) = {6, 7};
Line(7) = {7, 4};
Curve Loop(2) = {4, 5, 6, 7};
Plane Surface(2) = {2};
Physical Surface("slope") = {1};
Physical Surface("block") = {2};
