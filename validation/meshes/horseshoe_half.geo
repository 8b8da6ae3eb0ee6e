// Half of a D-shaped (horseshoe-like) tunnel, 6 m wide and 6 m high (a flat floor at y = -3 m, straight
// walls x = +-3 m up to y = 0, a semicircular roof of radius 3 m), in a 30 m x 60 m block; x = 0 is the
// symmetry plane. Quadrilaterals only (recombined, then subdivided), first order.
// Physical ids (boundary ids for rockcreep's structure.boundaries):
//   1 the tunnel's wall (floor, side wall, roof): excavation
//   2 the far boundaries x = 30 m and y = 30 m: far_field
//   3 the symmetry plane x = 0 (below and above the tunnel): roller
//   4 the bottom y = -30 m: roller
// Regenerate the mesh: gmsh -2 -format msh2 horseshoe_half.geo -o horseshoe_half.msh
h_wall = 0.4;
h_far = 6.0;
Point(1) = {0, -3, 0, h_wall};     // floor centre (invert)
Point(2) = {3, -3, 0, h_wall};     // floor corner
Point(3) = {3, -1.5, 0, h_wall};   // side wall, mid-height
Point(4) = {3, 0, 0, h_wall};      // springline (the roof starts)
Point(5) = {0, 0, 0, h_wall};      // the roof's centre
Point(6) = {0, 3, 0, h_wall};      // crown
Point(7) = {0, -30, 0, h_far};
Point(8) = {30, -30, 0, h_far};
Point(9) = {30, 30, 0, h_far};
Point(10) = {0, 30, 0, h_far};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Circle(4) = {4, 5, 6};
Line(5) = {6, 10};
Line(6) = {10, 9};
Line(7) = {9, 8};
Line(8) = {8, 7};
Line(9) = {7, 1};
Curve Loop(1) = {1, 2, 3, 4, 5, 6, 7, 8, 9};
Plane Surface(1) = {1};
Physical Curve(1) = {1, 2, 3, 4};
Physical Curve(2) = {6, 7};
Physical Curve(3) = {5, 9};
Physical Curve(4) = {8};
Physical Surface(1) = {1};
Mesh.RecombineAll = 1;
Mesh.Algorithm = 6;             // frontal-Delaunay triangles
Mesh.RecombinationAlgorithm = 1;  // blossom: recombined into quadrilaterals
Mesh.SubdivisionAlgorithm = 1;  // every cell a quadrilateral
Mesh.ElementOrder = 1;
