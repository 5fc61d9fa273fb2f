// CGAL's Variational Shape Approximation (L21 metric) timed on an OFF mesh, for bench_cgal.py:
//   vsa MESH.off N_PROXIES N_ITERATIONS N_RELAXATIONS  ->  one JSON line on stdout.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Variational_shape_approximation.h>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <fstream>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Surface_mesh<K::Point_3> Mesh;
typedef boost::property_map<Mesh, boost::vertex_point_t>::type Vpm;
typedef CGAL::Surface_mesh_approximation::L21_metric_plane_proxy<Mesh> L21;
typedef CGAL::Variational_shape_approximation<Mesh, Vpm, L21> VSA;
namespace VSAP = CGAL::Surface_mesh_approximation;

int main(int argc, char** argv) {
  if (argc != 5) { std::fprintf(stderr, "usage: vsa MESH.off N_PROXIES N_ITERATIONS N_RELAXATIONS\n"); return 2; }
  Mesh mesh;
  std::ifstream in(argv[1]);
  if (!(in >> mesh)) { std::fprintf(stderr, "%s: cannot read OFF\n", argv[1]); return 2; }
  const std::size_t k = std::atoi(argv[2]), iters = std::atoi(argv[3]), relax = std::atoi(argv[4]);
  std::clock_t t0 = std::clock();  // CPU time, as the Python side measures
  L21 metric(mesh, get(boost::vertex_point, mesh));
  VSA vsa(mesh, get(boost::vertex_point, mesh), metric);
  vsa.initialize_seeds(CGAL::parameters::seeding_method(VSAP::HIERARCHICAL)
                           .max_number_of_proxies(k).number_of_relaxations(relax));
  std::clock_t t1 = std::clock();
  vsa.run(iters);
  std::clock_t t2 = std::clock();
  double seed_s = double(t1 - t0) / CLOCKS_PER_SEC;
  double run_s = double(t2 - t1) / CLOCKS_PER_SEC;
  std::printf("{\"faces\": %zu, \"proxies\": %zu, \"seeding_s\": %.6f, \"lloyd_s\": %.6f, \"total_s\": %.6f, "
              "\"energy\": %.9g}\n", (std::size_t)num_faces(mesh), vsa.number_of_proxies(), seed_s, run_s,
              seed_s + run_s, (double)vsa.compute_total_error());
  return 0;
}
