// CGAL's Poisson surface reconstruction on a point file, for the side-by-side benchmark in
// bench/scan_bench.sh (built by that script, not by CMake: the tests and the product never need
// CGAL). Points are read and cleaned by the scan module so both methods see the same input;
// unoriented scans get CGAL's own normals (jet fitting + MST orientation), timed separately.
//
//   cgal_poisson INPUT OUTPUT.off [SM_RADIUS SM_DISTANCE]
// SM_RADIUS and SM_DISTANCE are the mesher's bounds relative to the average spacing (CGAL's
// defaults 30 and 0.375; smaller values give a finer mesh). Prints one line: normals=S poisson=S total=S peak_mb=M vertices=N faces=N
#include <sys/resource.h>

#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/compute_average_spacing.h>
#include <CGAL/jet_estimate_normals.h>
#include <CGAL/mst_orient_normals.h>
#include <CGAL/poisson_surface_reconstruction.h>
#include <CGAL/property_map.h>

#include "scan/scan.hpp"

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Vector = Kernel::Vector_3;
using PointWithNormal = std::pair<Point, Vector>;
using Mesh = CGAL::Surface_mesh<Point>;

static double seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

int main(int argc, char** argv) {
  if (argc != 3 && argc != 5) {
    std::fprintf(stderr, "usage: cgal_poisson INPUT OUTPUT.off [SM_RADIUS SM_DISTANCE]\n");
    return 2;
  }
  const auto t0 = std::chrono::steady_clock::now();
  furrow::scan::PointCloud cloud;
  std::string error, problem;
  if (!furrow::scan::read_point_file(argv[1], cloud, error)) {
    std::fprintf(stderr, "cgal_poisson: %s\n", error.c_str());
    return 1;
  }
  furrow::scan::CleanReport clean;
  if (!furrow::scan::clean_points(cloud, clean, problem)) {
    std::fprintf(stderr, "cgal_poisson: %s: %s\n", argv[1], problem.c_str());
    return 1;
  }
  std::vector<PointWithNormal> points;
  points.reserve(cloud.points.size());
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    const auto& p = cloud.points[i];
    const Vector n = cloud.normals.empty() ? Vector(0, 0, 0)
                                           : Vector(cloud.normals[i].x, cloud.normals[i].y, cloud.normals[i].z);
    points.emplace_back(Point(p.x, p.y, p.z), n);
  }
  const auto point_map = CGAL::First_of_pair_property_map<PointWithNormal>();
  const auto normal_map = CGAL::Second_of_pair_property_map<PointWithNormal>();

  const auto t1 = std::chrono::steady_clock::now();
  if (cloud.normals.empty()) {
    const unsigned k = 12;
    CGAL::jet_estimate_normals<CGAL::Sequential_tag>(
        points, k, CGAL::parameters::point_map(point_map).normal_map(normal_map));
    auto unoriented = CGAL::mst_orient_normals(points, k, CGAL::parameters::point_map(point_map).normal_map(normal_map));
    points.erase(unoriented, points.end());
  }
  const auto t2 = std::chrono::steady_clock::now();
  const double spacing =
      CGAL::compute_average_spacing<CGAL::Sequential_tag>(points, 6, CGAL::parameters::point_map(point_map));
  Mesh mesh;
  const double sm_radius = argc == 5 ? std::atof(argv[3]) : 30.0;
  const double sm_distance = argc == 5 ? std::atof(argv[4]) : 0.375;
  const bool ok = CGAL::poisson_surface_reconstruction_delaunay(points.begin(), points.end(), point_map, normal_map,
                                                                mesh, spacing, 20.0, sm_radius, sm_distance);
  const auto t3 = std::chrono::steady_clock::now();
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  if (!ok) {
    std::fprintf(stderr, "cgal_poisson: %s: reconstruction failed\n", argv[1]);
    return 1;
  }
  std::ofstream out(argv[2]);
  out.precision(17);
  out << "OFF\n" << mesh.number_of_vertices() << " " << mesh.number_of_faces() << " 0\n";
  for (auto v : mesh.vertices()) out << mesh.point(v) << "\n";
  for (auto f : mesh.faces()) {
    std::vector<size_t> ids;
    for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) ids.push_back(size_t(v));
    out << ids.size();
    for (size_t id : ids) out << " " << id;
    out << "\n";
  }
  std::printf("normals=%.3f poisson=%.3f total=%.3f peak_mb=%.1f vertices=%zu faces=%zu\n", seconds(t1, t2),
              seconds(t2, t3), seconds(t0, t3), double(ru.ru_maxrss) / 1024.0, size_t(mesh.number_of_vertices()),
              size_t(mesh.number_of_faces()));
  return 0;
}
