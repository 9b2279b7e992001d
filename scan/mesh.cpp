// Normals from a mesh's own faces: the faces' corner order made consistent across shared edges,
// each piece turned to face outward, then area-weighted vertex normals.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "scan/scan.hpp"

namespace furrow::scan {

namespace {

// Faces meeting at an edge used by exactly two faces, and whether their corner orders agree
// there (a consistent pair runs the edge in opposite directions).
struct FaceLink {
  uint32_t face;
  bool reversed;  // the neighbour's corner order disagrees with this face's
};

// CSR adjacency of the faces over their manifold edges; counts the edges with more than two faces.
void link_faces(const std::vector<Face>& faces, std::vector<uint32_t>& start, std::vector<FaceLink>& links,
                size_t& non_manifold, size_t& boundary) {
  struct HalfEdge {
    uint64_t key;   // the edge's two corners, lower first
    uint32_t face;
    bool forward;   // the face runs the edge from the lower corner to the higher
  };
  std::vector<HalfEdge> half(faces.size() * 3);
  for (size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = faces[f].v[k], b = faces[f].v[(k + 1) % 3];
      half[3 * f + size_t(k)] = {uint64_t(std::min(a, b)) << 32 | std::max(a, b), uint32_t(f), a < b};
    }
  std::sort(half.begin(), half.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.key != y.key ? x.key < y.key : x.face < y.face;
  });
  non_manifold = boundary = 0;
  std::vector<std::pair<uint32_t, FaceLink>> pairs;
  for (size_t i = 0; i < half.size();) {
    size_t j = i;
    while (j < half.size() && half[j].key == half[i].key) ++j;
    if (j - i == 2) {
      const bool reversed = half[i].forward == half[i + 1].forward;
      pairs.push_back({half[i].face, {half[i + 1].face, reversed}});
      pairs.push_back({half[i + 1].face, {half[i].face, reversed}});
    } else if (j - i == 1) {
      ++boundary;  // on one face only: the rim of an opening
    } else if (j - i > 2) {
      ++non_manifold;  // three or more faces on one edge: orientation does not travel across it
    }
    i = j;
  }
  start.assign(faces.size() + 1, 0);
  for (const auto& p : pairs) ++start[p.first + 1];
  for (size_t f = 0; f < faces.size(); ++f) start[f + 1] += start[f];
  links.resize(pairs.size());
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  for (const auto& p : pairs) links[fill[p.first]++] = p.second;
}

Point3 face_area_vector(const std::vector<Point3>& points, const Face& f) {
  const Point3& a = points[f.v[0]];
  return cross(points[f.v[1]] - a, points[f.v[2]] - a);  // twice the area, along the normal
}

}  // namespace

void mesh_normals(const std::vector<Point3>& points, std::vector<Face>& faces, std::vector<Point3>& normals,
                  std::vector<uint8_t>& has_normal, MeshReport& report) {
  report = MeshReport{};
  report.faces = faces.size();
  std::vector<uint32_t> start;
  std::vector<FaceLink> links;
  link_faces(faces, start, links, report.non_manifold_edges, report.boundary_edges);

  // Each edge-connected piece: corner orders made to agree by a breadth-first walk, the
  // majority of the file's own orders kept, then the piece turned if it encloses negative volume.
  std::vector<int8_t> turn(faces.size(), -1);  // -1: not reached yet
  std::vector<uint32_t> piece;
  const Bounds box = bounds_of(points);
  for (size_t first = 0; first < faces.size(); ++first) {
    if (turn[first] >= 0) continue;
    ++report.pieces;
    piece.assign(1, uint32_t(first));
    turn[first] = 0;
    for (size_t q = 0; q < piece.size(); ++q) {
      const uint32_t f = piece[q];
      for (uint32_t l = start[f]; l < start[f + 1]; ++l) {
        const FaceLink& link = links[l];
        const int8_t want = int8_t(turn[f] ^ (link.reversed ? 1 : 0));
        if (turn[link.face] < 0) {
          turn[link.face] = want;
          piece.push_back(link.face);
        } else if (turn[link.face] != want) {
          ++report.conflicting_edges;  // a Moebius-like piece: no order agrees everywhere
        }
      }
    }
    size_t turned = 0;
    for (uint32_t f : piece) turned += size_t(turn[f]);
    const bool invert = 2 * turned > piece.size();
    report.faces_turned += invert ? piece.size() - turned : turned;
    if (invert)
      for (uint32_t f : piece) turn[f] ^= 1;
    // Signed volume of the cones from the piece's centre to its faces: clearly negative means the
    // faces look inward. A nearly flat open piece has no clear sign and keeps the file's order.
    Point3 centre;
    for (uint32_t f : piece)
      for (uint32_t c : faces[f].v) centre = centre + points[c];
    centre = centre * (1.0 / (3.0 * double(piece.size())));
    double volume = 0, area = 0;
    for (uint32_t f : piece) {
      const Point3 n = face_area_vector(points, faces[f]) * (turn[f] ? -1.0 : 1.0);
      volume += dot(points[faces[f].v[0]] - centre, n);
      area += norm(n);
    }
    if (volume < -0.01 * area * box.diagonal()) {
      for (uint32_t f : piece) turn[f] ^= 1;
      ++report.pieces_turned;
    }
  }
  for (size_t f = 0; f < faces.size(); ++f)
    if (turn[f] == 1) std::swap(faces[f].v[1], faces[f].v[2]);

  normals.assign(points.size(), Point3{});
  for (const Face& f : faces) {
    const Point3 n = face_area_vector(points, f);
    for (uint32_t c : f.v) normals[c] = normals[c] + n;
  }
  has_normal.assign(points.size(), 0);
  for (size_t i = 0; i < points.size(); ++i) {
    const double len = norm(normals[i]);
    if (len > 0 && std::isfinite(len)) {
      normals[i] = normals[i] * (1 / len);
      has_normal[i] = 1;
    } else {
      normals[i] = Point3{};
      ++report.points_without_faces;
    }
  }
}

}  // namespace furrow::scan
