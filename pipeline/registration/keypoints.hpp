#pragma once

// Keypoints for the coarse registration (thesis §4.5, after the previous framework, §3): "the
// vertices of the free boundary triangles of the Delaunay Triangulation". In MATLAB,
// freeBoundary(delaunayTriangulation(x, y, z)) of a 3D point set gives the boundary facets of its
// Delaunay tetrahedralisation - the facets that belong to one tetrahedron only, which are the
// faces of the convex hull. In 3D that is what is computed here, with CGAL's
// Delaunay_triangulation_3: the finite vertices joined to its infinite vertex, i.e. the vertices
// of the free-boundary (hull) triangles. On a torso view they are the silhouette's rim and the
// outermost points of the front (breasts, shoulders): a few hundred to a few thousand points of
// tens of thousands (counts are reported with every registration).

#include <Eigen/Core>
#include <vector>

namespace tb::reg {

// Indices of the keypoints of `points`, ascending. Fewer than 4 points (or all coplanar): all.
std::vector<std::size_t> delaunay_boundary_keypoints(const std::vector<Eigen::Vector3f>& points);

}  // namespace tb::reg
